"""The documentation is a reference, not a lab notebook (issue 27): every `docs/…` path named in the code or the docs
exists, no page outside docs/notes/ has a diary heading, every page is under the size a newcomer reads in one sitting
(generated references excepted), and the notes are dated. Also: tests import in-repo modules plainly."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
NOTES = DOCS / "notes"
MAX_BYTES = 15 * 1024

#: generated pages (exempt from the size limit) -> the test that keeps each one current
GENERATED = {
    "scenes.md": "tests/pipeline/test_scene_schema.py::test_docs_scene_reference_is_current",
    "effects.md": "tests/pipeline/test_scene_schema.py::test_docs_effects_table_is_current",
    "verification-dem.md": "tests/pipeline/test_verification.py::test_docs_verification_lists_the_catalogue",
    "verification-cg.md": "tests/pipeline/test_verification.py::test_docs_verification_lists_the_catalogue",
    "verification-fem.md": "tests/pipeline/test_verification.py::test_docs_verification_lists_the_catalogue",
}
#: pages over the limit whose cut belongs to another piece of work; each must still be over (else drop it here)
OVERSIZE_PENDING: dict[str, str] = {}

SOURCE_DIRS = ("dem", "coarse_grain", "fem", "pipeline", "meshes", "scenes", "tests", "benchmarks", "docs",
               "workflow", "scripts", "config")
SOURCE_FILES = ("README.md", "Snakefile", "Makefile", "pyproject.toml")
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".smk", ".toml", ".txt", ".cfg", ".sh", ""}

ORDINALS = ("first second third fourth fifth sixth seventh eighth ninth tenth eleventh twelfth thirteenth "
            "fourteenth fifteenth sixteenth seventeenth eighteenth nineteenth twentieth").split()
MONTHS = ("january february march april may june july august september october november december "
          "jan feb mar apr jun jul aug sep sept oct nov dec").split()
DIARY = [
    (re.compile(r"\b(19|20)\d\d-\d\d(-\d\d)?\b"), "a date"),
    (re.compile(rf"\b({'|'.join(MONTHS)})\.?\s+(\d{{1,2}},?\s+)?(19|20)\d\d\b", re.I), "a date"),
    (re.compile(rf"\b({'|'.join(ORDINALS)}|\d+(st|nd|rd|th))\b\s+(session|day|week|run|attempt)", re.I),
     "an ordinal day of work"),
    (re.compile(rf"^#+\s*({'|'.join(ORDINALS)})\b", re.I), "an ordinal day of work"),
    (re.compile(r"\b(this|last|previous|next|earlier|later)\s+session\b|\bsessions?\s+\d", re.I), "a session"),
    (re.compile(r"\b(today|yesterday|tonight|this morning)\b", re.I), "a day of work"),
]


def _pages(include_notes=False):
    for p in sorted(DOCS.rglob("*.md")):
        if include_notes or NOTES not in p.parents:
            yield p


def _headings(text):
    fence = False
    for i, line in enumerate(text.splitlines(), 1):
        if line.lstrip().startswith("```"):
            fence = not fence
            continue
        if not fence and re.match(r"#{1,6}\s", line):
            yield i, line


def _sources():
    for name in SOURCE_FILES:
        if (ROOT / name).is_file():
            yield ROOT / name
    for d in SOURCE_DIRS:
        for p in (ROOT / d).rglob("*"):
            if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts:
                yield p


# `docs/<path>`: stops at a placeholder (<scene>, {x}, *), so only literal paths are checked
DOC_PATH = re.compile(r"(?<![\w/.-])docs/[\w./-]*[\w/]")


def _named_doc_paths(text):
    for m in DOC_PATH.finditer(text):
        after = text[m.end():m.end() + 1]
        if after in "<{*":
            continue
        yield m.group(0).rstrip(".")


def test_every_named_docs_path_exists():
    missing = []
    for src in _sources():
        try:
            text = src.read_text()
        except UnicodeDecodeError:
            continue
        for path in _named_doc_paths(text):
            if not (ROOT / path).exists():
                missing.append(f"{src.relative_to(ROOT)}: {path}")
    assert not missing, "\n".join(sorted(set(missing)))


def _slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lstrip("#").strip().lower()).replace(" ", "-")


def test_relative_links_in_docs_exist():
    """Markdown links between pages (e.g. `[x](fem-flow.md#mass)`, `![](img/a.png)`) point at files, and at headings,
    that exist."""
    bad = []
    for page in list(_pages(include_notes=True)) + [ROOT / "README.md"]:
        for target, anchor in re.findall(r"\]\(([^)\s#]*)(?:#([^)\s]*))?\)", page.read_text()):
            if re.match(r"[a-z]+:", target):
                continue
            path = page.parent / target if target else page
            if not path.exists():
                bad.append(f"{page.relative_to(ROOT)}: {target}")
            elif anchor and path.suffix == ".md" and anchor not in {_slug(h) for _, h in _headings(path.read_text())}:
                bad.append(f"{page.relative_to(ROOT)}: {target}#{anchor}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("page", list(_pages()), ids=lambda p: str(p.relative_to(DOCS)))
def test_no_diary_heading(page):
    hits = [f"line {i}: {line!r} ({why})" for i, line in _headings(page.read_text())
            for rx, why in DIARY if rx.search(line)]
    assert not hits, f"{page.relative_to(ROOT)}: diary headings belong in docs/notes/:\n" + "\n".join(hits)


@pytest.mark.parametrize("page", list(_pages()), ids=lambda p: str(p.relative_to(DOCS)))
def test_page_size(page):
    rel = str(page.relative_to(DOCS))
    size = page.stat().st_size
    if rel in GENERATED:
        return
    if rel in OVERSIZE_PENDING:
        assert size > MAX_BYTES, f"{rel} is now {size} B: remove it from OVERSIZE_PENDING"
        return
    assert size <= MAX_BYTES, (f"{rel} is {size} B > {MAX_BYTES} B: keep the reference, move history and "
                               "measurement logs to docs/notes/")


def test_generated_pages_exist_and_are_checked():
    for name, check in GENERATED.items():
        assert (DOCS / name).exists(), name
        if "::" in check:
            f, func = check.split("::")
            assert f"def {func}(" in (ROOT / f).read_text(), check
        else:
            assert "BEGIN GENERATED" in (DOCS / name).read_text(), name


def test_notes_are_dated():
    bad = [p.name for p in NOTES.glob("*.md") if not re.match(r"(19|20)\d\d-\d\d(-\d\d)?-[\w-]+\.md$", p.name)]
    assert not bad, bad


def test_diary_patterns_catch_diaries():
    """The patterns flag the headings the issue names and pass reference headings."""
    diary = ["### Tenth session: the full report's two failures", "### Current numbers (third session, 2026-12-12)",
             "## Quick scene (2026-12-12)", "### Previous session: r = 0.95 mm", "#### Eleventh day",
             "### Inlet components (this session)"]
    fine = ["## Equations (`fem/flow/solver.py`)", "### Known limits", "## Tiny scene (the cheap configuration)",
            "### Dense-bed benchmark (issue 3)"]
    flag = lambda h: any(rx.search(h) for rx, _ in DIARY)
    assert all(flag(h) for h in diary) and not any(flag(h) for h in fine)


def test_tests_import_in_repo_modules_plainly():
    """pytest.importorskip turns a broken in-repo import into a skip: only optional third-party modules may use it."""
    pkgs = ("dem", "coarse_grain", "fem", "pipeline", "meshes")
    rx = re.compile(r"importorskip\(\s*[\"']((?:%s)(?:\.[\w.]+)?)[\"']" % "|".join(pkgs))
    bad = [f"{p.relative_to(ROOT)}: {m}" for p in (ROOT / "tests").rglob("*.py") for m in rx.findall(p.read_text())]
    assert not bad, bad
