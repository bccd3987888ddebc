"""The documentation: every relative link in README.md and docs/*.md leads to a file and heading
that exist, the parameter table of docs/node.md is the one the code writes, and the pages name
CPUs and sections rather than "this machine" or issue numbers."""

from __future__ import annotations

import importlib.util
from pathlib import Path
import re

import pytest

from helpers import REPO

PAGES = [REPO / 'README.md', *sorted((REPO / 'docs').glob('*.md'))]
LINK = re.compile(r'(?<!!)\[[^\]]*\]\(([^)\s]+)\)')
FENCE = re.compile(r'^\s*(```|~~~)')


def prose_lines(path: Path) -> list[str]:
    """The page's lines outside fenced code blocks."""
    lines, fenced = [], False
    for line in path.read_text().splitlines():
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced:
            lines.append(line)
    return lines


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces as hyphens."""
    text = heading.strip().lower().replace('`', '')
    text = re.sub(r'[^\w\- ]', '', text)
    return text.replace(' ', '-')


def anchors(path: Path) -> set[str]:
    """Every heading anchor of a page, with GitHub's -1, -2 suffixes for repeated headings."""
    seen: dict[str, int] = {}
    found = set()
    for line in prose_lines(path):
        match = re.match(r'#{1,6}\s+(.*?)\s*#*\s*$', line)
        if not match:
            continue
        base = slug(match.group(1))
        count = seen.get(base, 0)
        seen[base] = count + 1
        found.add(base if count == 0 else f'{base}-{count}')
    return found


def relative_links(path: Path) -> list[str]:
    targets = []
    for line in prose_lines(path):
        for target in LINK.findall(re.sub(r'`[^`]*`', '', line)):
            if not re.match(r'[a-z][a-z0-9+.-]*:', target):  # http:, mailto:, ...
                targets.append(target)
    return targets


@pytest.mark.parametrize('page', PAGES, ids=lambda page: page.relative_to(REPO).as_posix())
def test_every_relative_link_resolves(page: Path) -> None:
    broken = []
    for target in relative_links(page):
        file_part, _, anchor = target.partition('#')
        linked = (page.parent / file_part).resolve() if file_part else page
        if not linked.exists():
            broken.append(f'{target}: no file {linked}')
        elif anchor and linked.suffix == '.md' and anchor not in anchors(linked):
            broken.append(f'{target}: no heading #{anchor} in {linked.name}')
    assert not broken, '\n'.join(broken)


def test_the_readme_and_docs_have_links_to_check() -> None:
    """The link check above reads real links (a broken pattern would pass vacuously)."""
    readme_links = relative_links(REPO / 'README.md')
    assert any(link.startswith('docs/node.md') for link in readme_links), readme_links
    assert 'parameters' in anchors(REPO / 'docs' / 'node.md')


def load_param_table():
    spec = importlib.util.spec_from_file_location('param_table', REPO / 'tools' / 'param_table.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_parameter_table_is_the_one_the_code_writes() -> None:
    param_table = load_param_table()
    page = (REPO / 'docs' / 'node.md').read_text()
    assert param_table.page_table(page) == param_table.markdown(), (
        'docs/node.md is stale: run python tools/param_table.py --write')


def test_the_parameter_table_lists_every_parameter_with_its_field_description() -> None:
    from volmap_ros import config

    param_table = load_param_table()
    rows = {row[0].strip('`'): row for row in param_table.rows()}
    for preset in config.PRESETS:
        rig = config.load_preset(preset)
        for name in config.parameter_defaults(rig):
            sensor = re.fullmatch(r'sensors\.(\w+)\.(\w+)', name)
            key = f'sensors.<name>.{sensor.group(2)}' if sensor else name
            assert key in rows, name
            assert rows[key][-1] == config.description(name) != '', name


@pytest.mark.parametrize('page', PAGES, ids=lambda page: page.relative_to(REPO).as_posix())
def test_pages_name_the_cpu_and_no_issue_numbers(page: Path) -> None:
    """Figures say which CPU measured them; "this machine" and "#15" mean nothing to a reader
    of another checkout."""
    text = '\n'.join(prose_lines(page))
    assert not re.search(r'\bthis\b[^.]{0,40}\bmachine\b', text, re.IGNORECASE)
    assert not re.search(r'(?<![\w&/])#\d+\b|\bissues? #?\d+\b', text, re.IGNORECASE)
