"""Output paths that pass a glance but would fail after the work: refused before it (part of #17).

Each case is one line on stderr, exit 2, and nothing written or changed."""

from __future__ import annotations

from pathlib import Path

import pytest

from teabot.cli import main


def _collide(tmp_path: Path, name: str) -> Path:
    out = tmp_path / "out"
    (out / name).mkdir(parents=True)
    return out


@pytest.mark.parametrize("argv, name", [
    (["run", "--no-record", "--max-attempts", "1"], "report.json"),
    (["run"], "episode.rrd"),
    (["execute", "--actions", "do_nothing"], "report.json"),
    (["experiment", "detection", "--seeds", "1", "--k", "0"], "detection.png"),
    (["experiment", "adversarial", "--seeds", "1", "--k-step", "36"], "results.csv"),
    (["experiment", "classic", "--env", "mountaincar", "--seeds", "1"], "fit_times.png"),
])
def test_a_folder_where_a_result_file_goes_is_refused_before_the_work(argv, name, tmp_path, capsys) -> None:
    out = _collide(tmp_path, name)
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{out / name} exists and is not a file" in err and err.count("\n") == 1
    assert sorted(p.name for p in out.iterdir()) == [name]


def test_a_dangling_link_and_names_too_long_are_refused(tmp_path, capsys) -> None:
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "nowhere")
    assert main(["experiment", "detection", "--out", str(link)]) == 2
    assert "is a link to nothing" in capsys.readouterr().err
    for argv in (["experiment", "detection", "--out", str(tmp_path / ("d" * 256))],
                 ["demos", "--out", str(tmp_path / ("f" * 250 + ".jsonl"))],
                 ["render", "--out", str(tmp_path / ("r" * 252 + ".png"))]):
        assert main(argv) == 2
        assert "is longer than 255 bytes" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link"]


def test_a_name_as_long_as_a_folder_takes_is_written(tmp_path) -> None:
    target = tmp_path / ("s" * 249 + ".jsonl")  # 255 bytes: the temporary name must not be longer
    assert main(["demos", "--out", str(target), "--seed", "1"]) == 0
    assert target.is_file() and sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_render_into_a_folder_named_like_the_picture_is_refused(tmp_path, capsys) -> None:
    (tmp_path / "scene.png").mkdir()
    assert main(["render", "--out", str(tmp_path / "scene.png")]) == 2
    assert "is a folder, not a file" in capsys.readouterr().err


def test_a_new_run_clears_the_files_of_an_earlier_one_in_its_folder(tmp_path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    for name in ("report.json", "episode.rrd", "episode.rrd.partial"):
        (out / name).write_text("an earlier run")
    (out / "notes.txt").write_text("mine")
    assert main(["execute", "--actions", "do_nothing", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["episode.rrd", "notes.txt", "report.json"]
    assert (out / "report.json").read_text() != "an earlier run" and (out / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("argv", [["execute", "--actions", "do_nothing", "--seed", "-1"],
                                  ["render", "--out", "x.png", "--seed", "-1"]])
def test_a_negative_seed_is_refused_by_name(argv, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2 and "--seed: must be >= 0" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["execute", "--actions", "add_sugar", "--noise", "1e6"], "--noise must be within 0 ... 10"),
    (["execute", "--actions", "add_sugar", "--noise", "nan"], "--noise must be within 0 ... 10"),
    (["demos", "--noise", "1e6"], "noise scale must be within 0 ... 10"),
])
def test_a_noise_scale_beyond_the_physical_is_refused_by_name_before_any_work(argv, message, tmp_path,
                                                                              capsys) -> None:
    out = tmp_path / ("d.jsonl" if argv[0] == "demos" else "run")
    assert main([*argv, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err and not out.exists()
