"""The README's parameter table is generated from the declarations, and kept in sync."""

from pathlib import Path

from vs_ros.cli import params_markdown

ROOT = Path(__file__).resolve().parents[1]


def test_readme_parameter_table_matches_the_schema():
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    start = text.index('<!-- params:begin -->') + len('<!-- params:begin -->')
    end = text.index('<!-- params:end -->')
    assert text[start:end].strip() == params_markdown().strip(), \
        'README parameter table is stale: regenerate it with `vs-ros params`'
