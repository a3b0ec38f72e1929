"""``teabot render``: a PNG of the scene, and one-line errors for bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from teabot.cli import main


def test_render_writes_a_png_of_the_scene(tmp_path: Path) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), "--camera", "top", "--width", "160", "--height", "120", "--settle", "0"]) == 0
    pixels = np.asarray(Image.open(out))
    assert pixels.shape[:2] == (120, 160)
    assert pixels.std() > 10, "an image of something, not a blank"
    assert list(tmp_path.iterdir()) == [out]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--camera", "ceiling"], "unknown camera 'ceiling'"),
        (["--width", "5000"], "--width"),
        (["--settle", "-1"], "--settle"),
    ],
)
def test_render_rejects_bad_input_without_writing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    out = tmp_path / "scene.png"
    assert main(["render", "--out", str(out), *args]) == 2
    assert message in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_render_wants_a_png_in_an_existing_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["render", "--out", str(tmp_path / "scene.jpg")]) == 2
    assert main(["render", "--out", str(tmp_path / "missing" / "scene.png")]) == 2
    assert capsys.readouterr().err.count("error") == 2
