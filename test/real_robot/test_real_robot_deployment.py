"""
What docs/REAL_ROBOT.md says about isolating a deployment, checked on the PyPI wheels.

* ``ROS_DOMAIN_ID``: participants of different domains never discover each
  other; the same domain does;
* ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: processes on one host still
  find each other (single-host use loses nothing);
* SROS2: the wheels' Fast DDS is built without the security plugins, so with
  ``ROS_SECURITY_ENABLE=true`` and ``ROS_SECURITY_STRATEGY=Enforce`` a node
  refuses to start (it fails closed, it never runs unencrypted); with
  ``Permissive`` and no keystore it runs without security, as ROS 2 defines.
"""

from pathlib import Path
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.dds

#: a publisher in one process, a subscriber in another; prints what the subscriber saw
_PAIR = textwrap.dedent("""
    import sys, time
    import rclpy
    from rclpy.context import Context
    from std_msgs.msg import String
    role, domain = sys.argv[1], int(sys.argv[2])
    ctx = Context()
    rclpy.init(args=[], context=ctx, domain_id=domain)
    node = rclpy.create_node('deploy_' + role, context=ctx)
    if role == 'pub':
        pub = node.create_publisher(String, '/deploy_topic', 10)
        print('ready', flush=True)
        sys.stdin.readline()          # until the test is done
    else:
        deadline = time.monotonic() + float(sys.argv[3])
        while time.monotonic() < deadline and node.count_publishers('/deploy_topic') == 0:
            time.sleep(0.02)
        print('seen', node.count_publishers('/deploy_topic'), flush=True)
""")


def _env(**extra):
    from vs_ros.launcher import child_environment
    env = child_environment()
    env.update(extra)
    return env


def _publishers_seen(pub_domain, sub_domain, wait, **env):
    pub = subprocess.Popen([sys.executable, '-c', _PAIR, 'pub', str(pub_domain)],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                           env=_env(**env))
    try:
        assert pub.stdout.readline().strip() == 'ready'
        out = subprocess.run([sys.executable, '-c', _PAIR, 'sub', str(sub_domain), str(wait)],
                             capture_output=True, text=True, env=_env(**env), timeout=120)
        return int(out.stdout.split()[-1])
    finally:
        pub.communicate('done\n', timeout=30)


def test_ros_domain_id_separates_and_localhost_range_keeps_one_host_working():
    # same domain, discovery limited to this host: found (waits until it is)
    assert _publishers_seen(17, 17, 60.0, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST') == 1
    # another domain: never found (8 s is several times the slowest discovery seen here)
    assert _publishers_seen(17, 18, 8.0, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST') == 0


_NODE = textwrap.dedent("""
    import rclpy
    try:
        rclpy.init(args=['--ros-args', '--enclave', '/vs_ros'])
        rclpy.create_node('secure_probe')
        print('STARTED')
    except Exception as exc:
        print('REFUSED', str(exc).splitlines()[0])
""")


def _start_node(tmp_path: Path, strategy: str, keystore: bool) -> str:
    ks = tmp_path / 'keystore'
    if keystore:        # the layout `ros2 security create_enclave` writes (content unused)
        enclave = ks / 'enclaves' / 'vs_ros'
        enclave.mkdir(parents=True)
        for f in ('identity_ca.cert.pem', 'cert.pem', 'key.pem', 'permissions_ca.cert.pem',
                  'governance.p7s', 'permissions.p7s'):
            (enclave / f).write_text('placeholder\n')
    r = subprocess.run([sys.executable, '-c', _NODE], capture_output=True, text=True,
                       timeout=120, env=_env(ROS_SECURITY_ENABLE='true',
                                             ROS_SECURITY_STRATEGY=strategy,
                                             ROS_SECURITY_KEYSTORE=str(ks)))
    return r.stdout.strip().splitlines()[-1]


def test_sros2_enforce_fails_closed_on_the_pypi_fast_dds(tmp_path):
    out = _start_node(tmp_path, 'Enforce', keystore=True)
    assert out.startswith('REFUSED') and 'security' in out.lower(), out
    assert _start_node(tmp_path / 'none', 'Enforce', keystore=False).startswith('REFUSED')


def test_sros2_permissive_without_keystore_runs_unsecured(tmp_path):
    assert _start_node(tmp_path, 'Permissive', keystore=False) == 'STARTED'
