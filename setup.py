"""ament_python build of vs_ros (also a plain pip-installable package)."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'vs_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=['vs_ros', 'vs_ros.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config',
         glob('config/*.yaml') + glob('config/*.xml') + glob('config/*.rviz')),
        ('share/' + package_name + '/config/scenarios', glob('config/scenarios/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools', 'numpy', 'scipy', 'PyYAML'],
    zip_safe=True,
    maintainer='vs_ros developers',
    maintainer_email='vs-ros@example.org',
    description='Visual servoing for ROS 2 with spherical-projection features and learned '
                'inverse Jacobians.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'sim_robot = vs_ros.nodes.sim_robot:main',
            'feature_extractor = vs_ros.nodes.feature_extractor:main',
            'spherical_features = vs_ros.nodes.spherical_features:main',
            'controller = vs_ros.nodes.controller:main',
            'compose = vs_ros.nodes.compose:main',
            'jplus_learner = vs_ros.nodes.jplus_learner:main',
            'video_camera = vs_ros.nodes.video_camera:main',
            'vs-ros = vs_ros.cli:main',
        ],
    },
)
