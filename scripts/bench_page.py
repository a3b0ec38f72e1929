"""Run a benchmark and write its figures as a dated page of the documentation site.

    .venv/bin/python scripts/bench_page.py bench-sim -- .venv/bin/python scripts/bench_sim.py
    .venv/bin/python scripts/bench_page.py bench-reliability --title "200 layouts" -- \\
        .venv/bin/python scripts/bench_reliability.py --layouts 200 --jobs 2

The command runs as given; its output is shown while it runs and kept. The page,
``docs/benchmarks/DATE-NAME.md``, names the date, the machine, the versions (``teabot.versions``),
the git revision, the command and holds the output verbatim; a link to it is added to
``docs/benchmarks/index.md``. Figures of a particular day live there, not in the README or in
docstrings. The command's exit status is returned; a failed run writes no page.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGES = ROOT / "docs" / "benchmarks"
INDEX_MARK = "<!-- new pages are added below this line by scripts/bench_page.py -->"


def git_revision() -> str:
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    revision = git("rev-parse", "--short", "HEAD") or "unknown"
    return revision + (" (with uncommitted changes)" if git("status", "--porcelain", "--untracked-files=no") else "")


def machine() -> str:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    return f"{platform.platform()}, {platform.machine()}, {os.cpu_count()} cores, load {load} at the start"


def installed_versions() -> str:
    sys.path.insert(0, str(ROOT))
    from teabot.versions import versions

    return ", ".join(f"{name} {version}" for name, version in versions().items())


def run(command: list[str]) -> tuple[int, str]:
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    assert process.stdout is not None
    for line in process.stdout:
        sys.stdout.write(line)
        lines.append(line)
    return process.wait(), "".join(lines)


def page(title: str, command: list[str], output: str, started: datetime.datetime, seconds: float,
         header: dict[str, str]) -> str:
    fence = "````" if "```" in output else "```"  # the output may hold a fence of its own
    return "\n".join([
        f"# {title} ({started:%Y-%m-%d})",
        "",
        f"- **Date**: {started:%Y-%m-%d %H:%M} UTC, {seconds:.0f} s; git revision `{header['revision']}`.",
        f"- **Machine**: {header['machine']}.",
        f"- **Versions**: {header['versions']}.",
        f"- **Command**: `{shlex.join(command)}`",
        "",
        "## Output",
        "",
        fence + "text",
        output.rstrip("\n"),
        fence,
        "",
    ])


def add_to_index(path: Path, title: str) -> None:
    index = PAGES / "index.md"
    text = index.read_text()
    line = f"- [{title}]({path.name})"
    if line not in text:
        text = text.replace(INDEX_MARK, f"{INDEX_MARK}\n{line}") if INDEX_MARK in text else text.rstrip("\n") + f"\n{line}\n"
        index.write_text(text)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(usage="%(prog)s NAME [--title TITLE] -- COMMAND ...",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("name", help="the page's name after its date, e.g. bench-sim")
    parser.add_argument("--title", help="the page's title (default: the name)")
    split = argv.index("--") if "--" in argv else len(argv)
    args, command = parser.parse_args(argv[:split]), argv[split + 1:]
    if not command:
        parser.error("give the benchmark's command after --")
    header = {"revision": git_revision(), "machine": machine(), "versions": installed_versions()}
    started = datetime.datetime.now(datetime.timezone.utc)
    code, output = run(command)
    seconds = (datetime.datetime.now(datetime.timezone.utc) - started).total_seconds()
    if code != 0:
        print(f"bench_page: the command exited {code}; no page written", file=sys.stderr)
        return code
    title = args.title or args.name
    path = PAGES / f"{started:%Y-%m-%d}-{args.name}.md"
    path.write_text(page(title, command, output, started, seconds, header))
    add_to_index(path, f"{title} ({started:%Y-%m-%d})")
    print(f"bench_page: wrote {path.relative_to(ROOT)}; add it to mkdocs.yml's nav under Benchmarks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
