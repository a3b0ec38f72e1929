"""MkDocs hook (mkdocs.yml, ``hooks:``): the site's home page is README.md itself.

The README links to ``docs/PAGE.md`` so that it reads on a forge; on the site those pages sit
beside the home page, so the ``docs/`` prefix is dropped. One text, no copy to keep in step.
"""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ANN001 - MkDocs' hook signature
    if page.file.src_uri != "index.md":
        return markdown
    return re.sub(r"\]\(docs/([^)]+)\)", r"](\1)", README.read_text(encoding="utf-8"))
