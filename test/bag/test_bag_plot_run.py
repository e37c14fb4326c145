"""Issue 19: the figures of a run, checked from the data behind them (CSV, run.json)."""

import json
from pathlib import Path
import re

import bag_scenario as S
import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from vs_ros.bag.plot import math_label, plot_bag, read_csv
from vs_ros.bag.report import read_sweep_csv

REPO = Path(__file__).resolve().parents[2]
N = 12
#: one scenario per target kind of config/
KINDS = {'points': 'four_points_45deg', 'lines': 'lines_spherical',
         'circle': 'circle_perspective', 'sphere': 'sphere_perspective',
         'marked_sphere': 'cc_sphere_sn', 'polygon': 'polygon_perspective',
         'tags': 'apriltag_board'}


def _plot(tmp_path, config, **kw):
    bag = tmp_path / 'bag'
    poses = S.write_scenario_bag(bag, config, N, **kw)
    out = tmp_path / 'plots'
    notes = []
    pngs = plot_bag(bag, out, log=notes.append)
    return poses, out, pngs, json.loads((out / 'run.json').read_text()), notes


@pytest.mark.parametrize('kind', list(KINDS))
def test_every_target_kind(tmp_path, kind):
    cfg = REPO / 'config' / f'{KINDS[kind]}.yaml'
    poses, out, pngs, info, notes = _plot(tmp_path, cfg)
    assert not notes, notes
    assert [p.stem for p in pngs] == ['camera_velocity', 'condition_number',
                                      'image_trajectories', 'camera_path']
    # lockstep: the iteration axis, ending at the controller's count
    assert info['axis'] == 'iteration' and info['mode'] == 'lockstep'
    assert info['iterations_reported'] == N - 1 and info['x_end'] == N - 1
    vel = read_csv(out / 'camera_velocity.csv')
    assert vel['x'].max() == N - 1 and np.all(np.diff(vel['x']) == 1)
    assert read_csv(out / 'condition_number.csv')['x'].max() == N - 1
    # initial and final panels: rendered at the first and last recorded poses, and different
    panels = read_csv(out / 'image_trajectories_panels.csv')
    assert list(panels['source']) == [2, 2]
    assert list(panels['stamp_ns']) == [S.stamp(0), S.stamp(N - 1)]
    assert list(panels['x']) == [0, N - 1]
    assert panels['mean_abs_difference'][0] > 0.1            # grey levels
    assert panels['changed_fraction'][0] > 1e-4              # of the pixels
    assert np.all(panels['mean_level'] > 0.1)                 # the target is in both
    # 3D path: first and last drawn frames are the recorded poses
    frames = read_csv(out / 'camera_path_frames.csv')
    assert frames['pose_index'][0] == 0 and frames['pose_index'][-1] == N - 1
    for row, T in ((0, poses[0]), (-1, poses[-1])):
        np.testing.assert_allclose([frames[c][row] for c in 'xyz'], T[:3, 3], atol=1e-12)
        R = np.array([[frames[f'r{a}{b}'][row] for b in range(3)] for a in range(3)])
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-9)
    assert len(frames['x']) >= 3                               # and some in between
    assert info['scenario'] == cfg.name and info['law'] == 'current'
    assert info['result'].startswith('converged: yes') and 'x' in info['machine']


def test_realtime_axis_is_simulated_time(tmp_path):
    text = (REPO / 'config' / 'four_points_45deg.yaml').read_text()
    assert 'mode: lockstep' in text
    cfg = tmp_path / 'realtime.yaml'
    cfg.write_text(text.replace('mode: lockstep', 'mode: realtime'))
    _, out, _, info, _ = _plot(tmp_path, cfg)
    assert info['axis'] == 'time' and info['axis_label'] == 'simulated time (s)'
    # ends at the pose after the controller's last counted motion: (N - 1) s of sim time
    assert info['x_end'] == pytest.approx(N - 1)
    vel = read_csv(out / 'camera_velocity.csv')
    np.testing.assert_allclose(vel['x'], np.arange(N), atol=1e-6)


def test_active_law_is_shaded(tmp_path):
    laws = ['current'] * 5 + ['partitioned'] * (N - 5)
    _, _, _, info, _ = _plot(tmp_path, REPO / 'config' / 'four_points_45deg.yaml',
                             law='hybrid', active_laws=laws)
    # status i answers the image after i motions... and says which law produced motion i+1
    spans = info['active_law_spans']
    assert [s[2] for s in spans] == ['current', 'partitioned']
    assert spans[0][0] == 0 and spans[0][1] == spans[1][0] == 5 and spans[1][1] == N - 1


def test_switching_law_without_active_law_says_so(tmp_path):
    _, _, _, info, _ = _plot(tmp_path, REPO / 'config' / 'four_points_45deg.yaml',
                             law='jplus_bank')
    assert info['active_law_spans'] == [] and 'active law' in info['note']


def test_report_page_with_sweep(tmp_path):
    bag = tmp_path / 'bag'
    S.write_scenario_bag(bag, REPO / 'config' / 'four_points_45deg.yaml', N)
    sweep = tmp_path / 'sweep.csv'
    from vs_ros.core.experiments.sweep import CSV_FIELDS
    rows = [','.join(CSV_FIELDS)]
    for law, ok in (('current', 'True'), ('partitioned', 'True'), ('current', 'False')):
        rows.append(f'{law},roll_10,roll,{10 if ok == "True" else 170},{ok},{ok},converged,'
                    '40,1.5,3.1,12.5,0.0001,0.01')
    sweep.write_text('\n'.join(rows) + '\n')
    assert len(read_sweep_csv(sweep)) == 3
    from vs_ros.cli import main
    report = tmp_path / 'report.html'
    assert main(['plot', str(bag), '--out', str(tmp_path / 'p'), '--report', str(report),
                 '--sweep', str(sweep)]) == 0
    page = report.read_text()
    for text in ('four_points_45deg.yaml', 'current', 'converged: yes', 'machine',
                 'iteration (controller count', 'Basin of attraction', 'current</td><td>1 / 2'):
        assert text in page, text
    assert page.count('<img src="data:image/png;base64,') == 5       # 4 figures + basin
    pdf = tmp_path / 'report.pdf'
    assert main(['plot', str(bag), '--out', str(tmp_path / 'p'), '--report', str(pdf),
                 '--sweep', str(sweep)]) == 0
    raw = pdf.read_bytes()
    # a title page with the context, then the 4 figures and the basin
    assert raw.startswith(b'%PDF') and len(re.findall(rb'/Type /Page\b(?!s)', raw)) == 6
    bad = tmp_path / 'bad.csv'
    bad.write_text('a,b\n1,2\n')
    assert main(['plot', str(bag), '--out', str(tmp_path / 'p2'), '--report', str(report),
                 '--sweep', str(bad)]) == 2


def test_angular_components_in_degrees_and_wrapped(tmp_path):
    """A desired vector flags angles (velocity = 1): errors wrap to ±180° and are in degrees."""
    ts = get_typestore(Stores.ROS2_JAZZY)
    ty = ts.types
    labels = ['x0', 'alpha']
    s_star = np.array([0.1, np.pi - 0.05])
    alphas = np.array([-np.pi + 0.15, -np.pi + 0.05, np.pi - 0.02])   # across ±π

    def js(i, pos, vel=()):
        t = ty['builtin_interfaces/msg/Time'](sec=100 + i, nanosec=0)
        h = ty['std_msgs/msg/Header'](stamp=t, frame_id='c')
        return ts.serialize_cdr(ty['sensor_msgs/msg/JointState'](
            header=h, name=labels, position=np.asarray(pos, float),
            velocity=np.asarray(vel, float), effort=np.zeros(0)), 'sensor_msgs/msg/JointState')
    bag = tmp_path / 'ang'
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        cf = w.add_connection('/features', 'sensor_msgs/msg/JointState', typestore=ts)
        cd = w.add_connection('/features/desired', 'sensor_msgs/msg/JointState', typestore=ts)
        w.write(cd, 1, js(0, s_star, [0.0, 1.0]))
        for i, a in enumerate(alphas):
            w.write(cf, 10 + i, js(i, [0.1 + 0.01 * i, a]))
    plot_bag(bag, tmp_path / 'p')
    fe = read_csv(tmp_path / 'p' / 'feature_error.csv')
    np.testing.assert_allclose(fe['e_alpha'], [0.2, 0.1, 0.03], atol=1e-12)
    np.testing.assert_allclose(fe['e_alpha_deg'], np.rad2deg([0.2, 0.1, 0.03]), atol=1e-9)
    np.testing.assert_allclose(fe['norm'], np.hypot(fe['e_x0'], fe['e_alpha']))
    assert 'e_x0_deg' not in fe


def test_math_labels():
    assert math_label('x0') == '$x_{0}$'
    assert math_label('g_x') == '$g_{x}$'
    assert math_label('alpha2') == r'$\alpha_{2}$'
    assert math_label('rho') == r'$\rho$'
    assert math_label('tux') == r'$\mathrm{tux}$'
    assert math_label('l0.phi') == r'$\phi_{l0}$'
    assert math_label('c.s_x') == 'c.s_x'          # not a form we know: as it is


def test_every_target_kind_has_a_3d_drawing():
    """Each core kind is drawn by plot_scene.TARGET_3D or, failing that, by its RViz markers."""
    from vs_ros.bag.plot_scene import TARGET_3D
    from vs_ros.core.kinds import KINDS
    bare = [k for k in KINDS if k not in TARGET_3D and KINDS[k].markers is None]
    assert not bare


@pytest.mark.parametrize('kind', ['lines', 'polygon', 'marked_sphere'])
def test_marker_fallback_draws_the_same_target(kind):
    """The generic drawing from a kind's markers spans the same target as the specific one."""
    import matplotlib.pyplot as plt

    from vs_ros.bag.plot_scene import draw_markers, TARGET_3D
    from vs_ros.bag.scene import scenario_of
    from vs_ros.core.kinds import make_target
    from vs_ros.core.kinds import target_markers
    text = (REPO / 'config' / f'{KINDS[kind]}.yaml').read_text()
    target = make_target(scenario_of({'vs_ros.scenario_yaml': text})['controller'])
    fig = plt.figure()
    ax = fig.add_subplot(projection='3d')
    a = TARGET_3D[kind](ax, target)
    b = draw_markers(ax, target_markers(target))
    plt.close(fig)
    np.testing.assert_allclose(a.min(axis=0), b.min(axis=0), atol=0.02)
    np.testing.assert_allclose(a.max(axis=0), b.max(axis=0), atol=0.02)


def test_tag_drawing_from_corners():
    import matplotlib.pyplot as plt

    from vs_ros.bag.plot_scene import TARGET_3D

    class Board:
        kind = 'tags'

        def camera_points(self, cTo):
            sq = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * 0.05
            return np.vstack([sq + [-0.15, 0, 0], sq + [0.15, 0, 0]]) @ cTo[:3, :3].T
    fig = plt.figure()
    ax = fig.add_subplot(projection='3d')
    P = TARGET_3D['tags'](ax, Board())
    fig.canvas.draw()
    assert P.shape == (8, 3) and len(ax.collections[0].get_paths()) == 2
    plt.close(fig)
