"""The shipped RViz config shows the topics the nodes publish, with matching QoS."""

from pathlib import Path

from vs_ros.core.scenarios.schema import node_schema
import yaml

ROOT = Path(__file__).resolve().parents[1]
RVIZ = ROOT / 'config' / 'vs_ros.rviz'


def _displays():
    doc = yaml.safe_load(RVIZ.read_text(encoding='utf-8'))
    return doc, {d['Name']: d for d in doc['Visualization Manager']['Displays']}


def test_rviz_config_shows_the_published_topics():
    # topic names as the nodes declare them (relative → the default namespace)
    from vs_ros.nodes.runtime import TOPIC_IMAGE
    from vs_ros.nodes.sim_robot import (TOPIC_ARM_MARKERS, TOPIC_FRUSTUM, TOPIC_PATH,
                                        TOPIC_TARGET_MARKERS)
    from vs_ros.ros.overlay import TOPIC_OVERLAY
    doc, displays = _displays()
    topics = {d['Class'].split('/')[-1] + ' ' + d['Topic']['Value']
              for d in displays.values() if 'Topic' in d}
    assert topics == {f'MarkerArray /{TOPIC_TARGET_MARKERS}', f'MarkerArray /{TOPIC_FRUSTUM}',
                      f'Path /{TOPIC_PATH}', f'MarkerArray /{TOPIC_ARM_MARKERS}',
                      'Image /feature_extractor/' + TOPIC_OVERLAY.removeprefix('~/'),
                      f'Image /{TOPIC_IMAGE}'}
    # the target markers are latched: RViz must ask for transient local to get them
    assert displays['Target']['Topic']['Durability Policy'] == 'Transient Local'
    # the camera image is best effort (sensor data); the overlay is reliable
    assert displays['Camera image']['Topic']['Reliability Policy'] == 'Best Effort'
    frame = node_schema('sim_robot').specs['frames.world'].default
    assert doc['Visualization Manager']['Global Options']['Fixed Frame'] == frame


def test_rviz_config_is_installed_with_the_package():
    text = (ROOT / 'setup.py').read_text(encoding='utf-8')
    assert "glob('config/*.rviz')" in text
