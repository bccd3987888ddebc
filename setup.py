"""ament_python package volmap_ros; `pip install .` also pulls the ROS 2 Jazzy wheels."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'volmap_ros'

# The ROS 2 Jazzy Python wheels from the package index; a machine with ROS from apt already has
# them (build there with colcon, which does not install Python requirements).
ros_requires = [
    'ros-jazzy-rclpy[fastrtps]',
    'ros-jazzy-sensor-msgs',
    'ros-jazzy-std-msgs',
    'ros-jazzy-diagnostic-msgs',
    'ros-jazzy-rosgraph-msgs',
    'ros-jazzy-builtin-interfaces',
    'ros-jazzy-visualization-msgs',
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: [
        'weights/*.pt', 'weights/*.check.npz', 'weights/*.int8.xml', 'weights/*.int8.bin']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'LICENSE']),
        (os.path.join('share', package_name, 'config'),
         glob('config/*.yaml') + glob('config/*.xml')),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.xml')),
        (os.path.join('share', package_name, 'rviz'), glob('rviz/*.rviz')),
    ],
    python_requires='>=3.11',
    install_requires=[
        'setuptools',
        'numpy>=1.24',
        'pyyaml>=6',
        'torch>=2.2',
        'rosbags>=0.10',
        'mcap>=1.1',
        'mcap-ros2-support>=0.5',
        'tqdm>=4.60',
        'pillow>=9',
        'onnxruntime>=1.17',
        'onnx>=1.16',
        'openvino>=2024.0',
        'numba>=0.57',  # optional at run time: the compiled point stages (else numpy)
    ] + ros_requires,
    extras_require={
        'quantize': ['nncf>=3.4'],  # tools/precision_assets.py (the int8 IR) only
        'test': ['pytest>=7', 'pytest-xdist>=3', 'colcon-common-extensions',
                 'ros-jazzy-ament-flake8', 'flake8', 'flake8-quotes', 'flake8-import-order',
                 'flake8-builtins', 'flake8-comprehensions',
                 'matplotlib'],  # tools/pareto_plot.py (the sweep's plot) only
    },
    zip_safe=True,
    maintainer='volmap_ros maintainers',
    maintainer_email='volmap@example.com',
    description='VolMap real-time LiDAR segmentation for a five-LiDAR cocoon (ROS 2 Jazzy).',
    license='Apache-2.0',
    license_files=['LICENSE'],
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'segmenter = volmap_ros.ros.shutdown:segmenter',
            'replay = volmap_ros.ros.shutdown:replay',
            'volmap = volmap_ros.cli:main',
        ],
    },
)
