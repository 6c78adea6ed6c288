import os
from glob import glob

from setuptools import find_packages, setup

package_name = "quad_rl"


def config_data_files():
    """Install everything under config/ (recursively) to share/<pkg>/config/, keeping the tree."""
    by_dir = {}
    for path in sorted(glob("config/**/*", recursive=True)):
        if os.path.isfile(path):
            dest = os.path.join("share", package_name, os.path.dirname(path))
            by_dir.setdefault(dest, []).append(path)
    return sorted(by_dir.items())


setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        *config_data_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="quad-bench founders",
    maintainer_email="founders@quad-bench.dev",
    description=(
        "Reinforcement-learned tracking policy: observation and action scaling, policy "
        "network and its file format, and the policy node (50 Hz)."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "policy_node = quad_rl.ros.policy_node:main",
        ],
    },
)
