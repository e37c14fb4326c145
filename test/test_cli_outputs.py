"""What a new user runs into first (issue 17): CLI errors, folders, docs that match the code."""

import argparse
from pathlib import Path
import re

import pytest
from vs_ros.cli import main

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'four_points_45deg.yaml'


@pytest.mark.parametrize('name', ['x.jpgx', 'no_suffix'])
def test_render_to_an_unknown_image_format_is_a_clear_error(tmp_path, capsys, name):
    assert main(['render', str(CONFIG), '--out', str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('vs-ros: error: cannot write') and err.count('\n') == 1
    assert not (tmp_path / name).exists()


def test_render_and_learn_create_the_output_folders(tmp_path, capsys):
    assert main(['render', str(CONFIG), '--out', str(tmp_path / 'a' / 'b.png')]) == 0
    assert (tmp_path / 'a' / 'b.png').is_file()
    assert main(['learn', str(CONFIG), '--out', str(tmp_path / 'nodir' / 'J.npz'),
                 '--samples', '30']) == 0
    assert (tmp_path / 'nodir' / 'J.npz').is_file()


def _subparser(name: str, monkeypatch) -> argparse.ArgumentParser:
    """Return the argparse subparser ``name`` that ``vs-ros`` builds."""
    seen = {}

    class Built(Exception):
        pass

    def grab(self, args=None, namespace=None):
        seen['root'] = self
        raise Built
    monkeypatch.setattr(argparse.ArgumentParser, 'parse_args', grab)
    with pytest.raises(Built):
        main(['params'])
    monkeypatch.undo()
    sub = next(a for a in seen['root']._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices[name]


def test_the_readme_teach_usage_matches_the_cli(monkeypatch):
    row = next(ln for ln in (ROOT / 'README.md').read_text().splitlines()
               if ln.startswith('| `vs-ros teach'))
    usage = row.split('`')[1]
    parser = _subparser('teach', monkeypatch)
    flags = {o: a for a in parser._actions for o in a.option_strings}
    for opt, arg in re.findall(r'(--[a-z-]+)(?: ([A-Z/_]+))?', usage):
        assert opt in flags, (opt, usage)
        takes_value = flags[opt].nargs != 0
        assert takes_value == bool(arg), (opt, 'README and CLI disagree on its argument')


def test_setup_links_every_node_for_ros2_run():
    text = (ROOT / 'setup.py').read_text()
    nodes = re.findall(r"'(\w+) = vs_ros\.nodes\.\w+:main'", text)
    loop = re.search(r'for n in ([\w ]+); do', (ROOT / 'scripts' / 'setup.sh').read_text())
    assert set(nodes) <= set(loop.group(1).split()), nodes


def test_no_developer_machine_paths_in_docs_and_benchmarks():
    files = list((ROOT / 'docs').glob('*.md')) + list((ROOT / 'bench').glob('*.py')) + [
        ROOT / 'README.md']
    bad = [(f.name, m) for f in files
           for m in re.findall(r'/(?:work|home|root)/[\w./-]+', f.read_text())]
    assert bad == []


def test_bench_requirements_pin_what_machinevisiontoolbox_imports():
    reqs = (ROOT / 'requirements-bench.txt').read_text()
    assert re.search(r'^tqdm==[\d.]+$', reqs, re.M)


def test_progress_frames_per_second_counts_a_slow_frame_and_reads_zero_without_one():
    from vs_ros.launcher import _progress_line, RATE_WINDOW
    state = {'status': 'running', 'err': 0.1, 'commands': 3}

    def rate(times, now, first):
        line = _progress_line(now, state, 0.0, 0.0, times, now, first)
        return float(re.search(r'([0-9.]+) frames/s', line).group(1))

    # one lockstep frame 1.4 s ago in a 2 s window: 0.5 frames/s, not 0
    assert rate([8.6], 10.0, 0.0) == pytest.approx(1 / RATE_WINDOW, abs=0.05)
    # steady 30 frames/s over the window
    times = [10.0 - k / 30 for k in range(int(30 * RATE_WINDOW))][::-1]
    assert rate(times, 10.0, 0.0) == pytest.approx(30.0, abs=0.1)
    # 0.5 s after the first frame: 15 frames are 30 frames/s (not averaged over 2 s)
    assert rate([9.5 + k / 30 for k in range(15)], 10.0, 9.5) == pytest.approx(30.0, abs=0.1)
    # nothing in the window: 0
    assert rate([5.0], 10.0, 0.0) == 0.0
    # the first frame, just arrived: not thousands of frames/s (it read 2498.4 once)
    assert rate([9.9996], 10.0, 9.9996) <= 1.0
    # two frames 1/30 s apart at the start: 30 frames/s
    assert rate([9.9, 9.9 + 1 / 30], 10.0, 9.9) == pytest.approx(30.0, abs=0.1)
