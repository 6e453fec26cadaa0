"""The README is a front door, and the pages it opens onto exist (STYLE.md point 20).

Fast checks on the text alone (no run):

- README.md is at most 200 lines;
- every page of docs/ is linked from README.md;
- every relative link in README.md and docs/*.md (Markdown links and images) names a file or
  folder of the repository that exists, and none leads outside it (no ``../shared``);
- the first scene's code block in the README is the same text as docs/first_scene.md's, so
  tests/io/test_first_scene.py, which runs the page's block, runs the README's too;
- nothing in the product points into notes/ any more (it left the repository).
"""
import glob
import os
import re

import pytest

from cipedem.testing import ROOT

README = os.path.join(ROOT, "README.md")
PAGES = sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def _read(path):
    with open(path, encoding="utf-8") as fh:
        return fh.read()


def _links(path):
    """The link targets of a Markdown file, code blocks and inline code left out."""
    text = re.sub(r"^```.*?^```", "", _read(path), flags=re.S | re.M)
    text = re.sub(r"`[^`\n]*`", "", text)
    return LINK.findall(text)


def test_readme_is_at_most_200_lines():
    n = len(_read(README).splitlines())
    assert n <= 200, f"README.md has {n} lines; the front door holds at most 200 (move the rest into docs/)"


def test_the_docs_pages_exist_and_the_readme_opens_onto_each():
    names = {os.path.basename(p) for p in PAGES}
    for page in ("first_scene.md", "method.md", "architecture.md", "scenes.md", "validation.md",
                 "performance.md", "running.md"):
        assert page in names, page
    linked = {os.path.normpath(t.split("#", 1)[0]) for t in _links(README)}
    for path in PAGES:
        assert os.path.relpath(path, ROOT) in linked, f"README.md links nowhere to {os.path.relpath(path, ROOT)}"


@pytest.mark.parametrize("path", [README] + PAGES, ids=lambda p: os.path.relpath(p, ROOT))
def test_every_relative_link_points_to_a_file_inside_the_repository(path):
    here = os.path.dirname(path)
    bad = []
    for target in _links(path):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue                                   # an address outside (none yet) or an anchor
        file = target.split("#", 1)[0]
        full = os.path.normpath(os.path.join(here, file))
        if os.path.relpath(full, ROOT).startswith(".."):
            bad.append(f"{target}: outside the repository")
        elif not os.path.exists(full):
            bad.append(f"{target}: no such file")
    assert not bad, bad


def test_no_page_sends_the_reader_outside_the_repository():
    for path in [README] + PAGES:
        assert "../shared" not in _read(path), os.path.relpath(path, ROOT)


def test_the_readme_first_scene_is_the_page_s_code():
    readme = PYTHON_BLOCK.findall(_read(README))
    page = PYTHON_BLOCK.findall(_read(os.path.join(ROOT, "docs", "first_scene.md")))
    assert len(readme) == 1 and len(page) == 1
    assert readme[0] == page[0], "README.md's first scene differs from docs/first_scene.md's (the one a test runs)"


def test_nothing_points_into_notes():
    hits = []
    for folder in ("src", "tests", "run", "cases", "docs"):
        for path in glob.glob(os.path.join(ROOT, folder, "**", "*"), recursive=True):
            if os.path.isfile(path) and path.endswith((".py", ".md", ".sh")) and path != __file__:
                if "notes/" in _read(path):
                    hits.append(os.path.relpath(path, ROOT))
    for path in (README, os.path.join(ROOT, "run", "case")):
        if "notes/" in _read(path):
            hits.append(os.path.relpath(path, ROOT))
    assert not hits, hits
