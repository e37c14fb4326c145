"""
``vs-ros``: the command line for machines with or without ros2cli.

``vs-ros run <config>``
    the four nodes as separate processes over DDS; progress, then a one-line
    summary; exit status 0 only if the camera reached the desired pose.
``vs-ros sim <config>``
    the same scenario through the same stages in the core (no DDS,
    deterministic).
``vs-ros params``
    the parameter reference (Markdown), generated from the declarations.
``vs-ros reproduce [--full|--quick] [--only NAME …] [--out docs/REPRODUCTION.md]``
    every seed claim from ``config/scenarios/*.yaml``, in the core; writes the
    report and its figures.
``vs-ros sweep <config> [--laws …] [--starts …] [--measurement …] [--out DIR]``
    the basin-of-attraction sweep of several laws over the large-rotation
    start set (docs/LARGE_ROTATION.md); a table, a CSV and a plot.
``vs-ros extract IMAGE [--config CFG] [--camera-info FILE] [--json] [--overlay OUT.png]``
    run the configured extractor (tags, dots) on a picture and print what it
    found (:mod:`vs_ros.extract`).
``vs-ros camera VIDEO|FOLDER|GLOB [--rate HZ] [--camera-info FILE] [--loop] [--namespace NS]``
    play a recording as the camera: the ``video_camera`` node publishes
    ``camera/image_raw`` + ``camera/camera_info`` (:mod:`vs_ros.nodes.video_camera`).
``vs-ros teach [--node NS/controller] [--save]``
    call the running controller's ``~/teach`` service: its current features
    become ``s*``; ``--save`` also calls ``~/save_desired`` (docs/REAL_ROBOT.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys


def _cmd_run(a) -> int:
    from .launcher import run_scenario
    try:
        out = run_scenario(a.config, timeout=a.timeout,
                           log_dir=Path(a.log_dir) if a.log_dir else None, quiet=a.quiet,
                           record=a.record, single_process=a.single_process,
                           namespace=a.namespace)
    except KeyboardInterrupt:        # the nodes are stopped by then
        print('vs-ros run: interrupted; nodes stopped', file=sys.stderr)
        return 130
    print(out.summary())
    return 0 if out.converged else 1


def _cmd_sim(a) -> int:
    from .core.loop.scenario import run
    from .core.scenarios.schema import load_scenario
    res = run(load_scenario(a.config), max_iterations=a.max_iterations)
    print(res.summary())
    return 0 if res.converged else 1


def _cmd_reproduce(a) -> int:
    from .core.experiments import reproduce
    out = a.out if a.out is not None else (None if a.quick else str(reproduce.DEFAULT_OUT))
    return reproduce.main(quick=a.quick, only=a.only, out=out or None)


def params_markdown() -> str:
    """Markdown tables of every node's parameters (shared ones under ``/**``)."""
    from .core.scenarios.schema import NODE_SCHEMAS, SHARED, SHARED_READ
    lines = []
    only = '; '.join(f'{n} only {", ".join(k)}' for n, k in SHARED_READ.items())
    shared = f'/** (every node{"; " + only if only else ""})'
    for title, schema in [(shared, SHARED)] + list(NODE_SCHEMAS.items()):
        lines += [f'#### `{title}`', '', '| parameter | type | default | accepted | live | '
                  'description |', '|---|---|---|---|---|---|']
        for s in schema:
            lines.append(f'| `{s.name}` | {s.type_name()} | `{s.default}` | {s.range_text()} | '
                         f'{"yes" if s.dynamic else "no"} | {s.description} |')
        lines.append('')
    return '\n'.join(lines)


def _cmd_plot(a) -> int:
    from .bag.plot import plot_bag
    out = Path(a.out) if a.out else Path(a.bag).with_name(Path(a.bag).name + '_plots')
    for f in plot_bag(a.bag, out, log=lambda text: print(f'vs-ros plot: {text}',
                                                         file=sys.stderr),
                      report=a.report, sweep=a.sweep):
        print(f)
    if a.report:
        print(a.report)
    return 0


def _cmd_render(a) -> int:
    """Render the scenario's initial camera image (optionally over the desired one) to PNG."""
    import cv2
    import numpy as np

    from .core.scenarios.schema import load_scenario
    from .core.stages.simulation import SimulationStage
    sim = SimulationStage.from_params(load_scenario(a.config)['sim_robot'])
    img = sim.render()
    if a.desired:
        if not hasattr(sim.robot, 'reset'):
            raise ValueError('--desired needs a free-flying camera')
        initial = img
        sim.robot.reset(sim.oTc_desired)
        img = np.maximum(initial, sim.render() // 2)
    out = Path(a.out)
    if not cv2.haveImageWriter(str(out)):
        raise ValueError(f'cannot write {out}: no image format for {out.suffix or "no suffix"!r}'
                         ' (use .png, .jpg, .tif, .bmp, …)')
    out.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(out), img):
        raise OSError(f'cannot write {out}')
    print(out, f'{img.shape[1]}x{img.shape[0]}', repr(sim.camera))
    return 0


def _cmd_learn(a) -> int:
    from .core.scenarios.schema import load_scenario
    from .core.stages.learned import learn_for_scenario
    cp = load_scenario(a.config)['controller']
    feature = a.feature or load_scenario(a.config)['spherical_features']['feature']
    if not a.scale > 0:
        raise ValueError(f'--scale must be > 0, got {a.scale}')
    J = learn_for_scenario(cp, feature, n_samples=a.samples or cp['jplus.samples'],
                           max_rotation=min(cp['jplus.max_rotation'] * a.scale, 3.14159),
                           max_translation=cp['jplus.max_translation'] * a.scale,
                           seed=cp['jplus.seed'])
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)      # like render
    path = J.save(a.out)
    print(f'{path}: J⊕ {J.matrix.shape[0]}x{J.matrix.shape[1]} on {feature}, '
          f'rank(Δs) = {J.rank}, {J.n_samples} samples')
    return 0


def _cmd_sweep(a) -> int:
    from .core.experiments import sweep
    return sweep.main(a.config, a.laws, a.starts, a.measurement, a.out, a.random, a.seed,
                      a.max_iterations, a.workers, a.roll_step)


def _cmd_params(a) -> int:
    print(params_markdown())
    return 0


def _cmd_teach(a) -> int:
    """Call the controller's ``~/teach`` (and ``~/save_desired``) Trigger service."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_srvs.srv import Trigger

    from .ros.service_call import call_service, ServiceCallError
    rclpy.init(args=[])
    node = rclpy.create_node('vs_ros_teach')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        ok = True
        for srv in [f'{a.node}/teach'] + ([f'{a.node}/save_desired'] if a.save else []):
            client = node.create_client(Trigger, srv)
            try:
                res = call_service(client, Trigger.Request(), timeout=a.timeout,
                                   executor=executor)
            except ServiceCallError as exc:
                print(f'vs-ros teach: {exc}', file=sys.stderr)
                return 1
            print(f'{srv}: {"ok" if res.success else "FAILED"}: {res.message}')
            ok = ok and res.success
        return 0 if ok else 1
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def _yaml_str(text: str) -> str:
    """Quote ``text`` as a YAML string for a ``-p name:=value`` ROS argument."""
    return "'" + str(text).replace("'", "''") + "'"


def camera_ros_args(a) -> list[str]:
    """Return the ``video_camera`` node's ROS arguments for ``vs-ros camera``'s options."""
    p = [f'source:={_yaml_str(a.source)}', f'loop:={"true" if a.loop else "false"}',
         f'encoding:={a.encoding}', f'wait_for_subscribers:={int(a.wait_for_subscribers)}',
         f'frames.camera:={_yaml_str(a.frame_id)}']
    if a.rate is not None:
        p.append(f'rate_hz:={float(a.rate)!r}')
    if a.camera_info:
        p.append(f'camera_info_file:={_yaml_str(a.camera_info)}')
    args = ['video_camera', '--ros-args']
    for x in p:
        args += ['-p', x]
    if a.namespace:
        from .launcher import check_namespace
        args += ['-r', f'__ns:={check_namespace(a.namespace)}']
    return args


def _cmd_camera(a) -> int:
    if a.rate is not None and not 0 < a.rate <= 1000:
        raise ValueError(f'--rate must be in (0, 1000] Hz, got {a.rate:g}')
    from .nodes.video_camera import main as video_camera_main
    return video_camera_main(camera_ros_args(a))


def main(argv=None) -> int:
    """Entry point of ``vs-ros``."""
    ap = argparse.ArgumentParser(prog='vs-ros', description=__doc__.strip().split('\n')[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    r = sub.add_parser('run', help='run the four nodes on a scenario (over DDS)')
    r.add_argument('config')
    r.add_argument('--timeout', type=float, default=120.0, help='seconds (default 120)')
    r.add_argument('--log-dir', default=None, help="write each node's output here")
    r.add_argument('--record', default=None, metavar='BAG', help='record the run to a bag')
    r.add_argument('--quiet', action='store_true')
    r.add_argument('--single-process', action='store_true',
                   help='the four nodes in one process and one executor')
    r.add_argument('--namespace', default=None, metavar='NS',
                   help='ROS namespace of the nodes (default: a new one per run, printed)')
    r.set_defaults(func=_cmd_run)
    s = sub.add_parser('sim', help='run a scenario in the core (no DDS)')
    s.add_argument('config')
    s.add_argument('--max-iterations', type=int, default=1000)
    s.set_defaults(func=_cmd_sim)
    rp = sub.add_parser('reproduce', help='run the seed-claim reproduction suite (issue 6)')
    g = rp.add_mutually_exclusive_group()
    g.add_argument('--full', dest='quick', action='store_false', help='every run (default)')
    g.add_argument('--quick', dest='quick', action='store_true', help='the reduced CI set')
    rp.add_argument('--only', nargs='+', default=None, metavar='NAME',
                    help='only these experiments (scenario file stems)')
    rp.add_argument('--out', default=None, help='report path (default docs/REPRODUCTION.md '
                    'for --full, none for --quick)')
    rp.set_defaults(func=_cmd_reproduce, quick=False)
    p = sub.add_parser('params', help='print the parameter reference')
    p.set_defaults(func=_cmd_params)
    sub.add_parser('record', help='record the vs_ros topics to a rosbag2 (MCAP) bag',
                   add_help=False)
    sub.add_parser('replay', help="republish a bag's images", add_help=False)
    pl = sub.add_parser('plot', help='thesis-style figures (PNG + CSV) from a bag')
    pl.add_argument('bag')
    pl.add_argument('--out', default=None, help='output folder (default <bag>_plots)')
    pl.add_argument('--report', default=None, metavar='HTML',
                    help='also write every figure on one page, with scenario, law, result')
    pl.add_argument('--sweep', default=None, metavar='CSV',
                    help='a vs-ros sweep CSV whose basin figure the report includes')
    pl.set_defaults(func=_cmd_plot)
    rd = sub.add_parser('render', help="render a scenario's initial camera image to PNG")
    rd.add_argument('config')
    rd.add_argument('--out', required=True)
    rd.add_argument('--desired', action='store_true', help='overlay the desired image')
    rd.set_defaults(func=_cmd_render)
    ln = sub.add_parser('learn', help='learn J⊕ for a scenario from its model (.npz)')
    ln.add_argument('config')
    ln.add_argument('--out', required=True)
    ln.add_argument('--feature', default=None, help="default: the scenario's feature")
    ln.add_argument('--samples', type=int, default=None)
    ln.add_argument('--scale', type=float, default=1.0,
                    help='× jplus.max_rotation / max_translation (default 1: the paper; 0.1 '
                    'gives a J⊕ that converges in ~50 iterations at 45°, docs/LARGE_ROTATION.md)')
    ln.set_defaults(func=_cmd_learn)
    from .core.experiments.sweep import DEFAULT_LAWS, STARTS, SWEEP_LAWS
    sw = sub.add_parser('sweep', help='basin of attraction of several laws (large rotations)')
    sw.add_argument('config')
    sw.add_argument('--laws', nargs='+', default=list(DEFAULT_LAWS), choices=list(SWEEP_LAWS),
                    metavar='LAW', help=f'laws to compare (default all: {", ".join(SWEEP_LAWS)})')
    sw.add_argument('--starts', choices=STARTS, default='both')
    sw.add_argument('--measurement', choices=('image', 'geometry'), default='image')
    sw.add_argument('--out', default=None, help='write sweep.csv and basin.png here')
    sw.add_argument('--random', type=int, default=30, help='number of random starts (30)')
    sw.add_argument('--seed', type=int, default=0, help='seed of the random starts (0)')
    sw.add_argument('--roll-step', type=float, default=10.0, help='roll grid step (deg, 10)')
    sw.add_argument('--max-iterations', type=int, default=300)
    sw.add_argument('--workers', type=int, default=0, help='processes (0 = up to 2 cores)')
    sw.set_defaults(func=_cmd_sweep)
    from .extract import add_parser as add_extract_parser
    add_extract_parser(sub)
    cm = sub.add_parser('camera', help='play a video or a folder of frames as the camera '
                        '(camera/image_raw + camera/camera_info)')
    cm.add_argument('source', help='a video file, a folder of frames, a quoted glob '
                    '("frames/*.png") or a numbered pattern (image.%%04d.pgm)')
    cm.add_argument('--rate', type=float, default=None, metavar='HZ',
                    help="frames per second (default: the video's own; a folder: 10)")
    cm.add_argument('--camera-info', default=None, metavar='FILE', help='camera_calibration '
                    'YAML published as camera/camera_info (default: a pinhole with f = the '
                    'image width)')
    cm.add_argument('--loop', action='store_true', help='start again after the last frame (a '
                    'single picture with --loop is an image_publisher)')
    cm.add_argument('--encoding', choices=('auto', 'mono8', 'bgr8'), default='auto',
                    help='image encoding (default auto: mono8 for grey frames, else bgr8)')
    cm.add_argument('--frame-id', default='camera_optical_frame', help='header frame id')
    cm.add_argument('--namespace', default=None, metavar='NS', help='ROS namespace (the '
                    'feature_extractor in the same namespace sees it)')
    cm.add_argument('--wait-for-subscribers', type=int, default=0, metavar='N',
                    help='send no frame before N subscribers on both topics (default 0)')
    cm.set_defaults(func=_cmd_camera)
    tc = sub.add_parser('teach', help="make the controller's current features s* (~/teach)")
    tc.add_argument('--node', default='/controller', help='controller node (default '
                    '/controller)')
    tc.add_argument('--save', action='store_true', help='also call ~/save_desired')
    tc.add_argument('--timeout', type=float, default=10.0, help='seconds (default 10)')
    tc.set_defaults(func=_cmd_teach)
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in ('record', 'replay'):     # their own argument parsers
        from .bag.record import record_main
        from .bag.replay import replay_main
        return (record_main if argv[0] == 'record' else replay_main)(argv[1:])
    a = ap.parse_args(argv)
    try:
        return a.func(a)
    except (ValueError, OSError) as exc:
        print(f'vs-ros: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    raise SystemExit(main())
