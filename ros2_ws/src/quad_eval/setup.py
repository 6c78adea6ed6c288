import os
from glob import glob

from setuptools import find_packages, setup

package_name = "quad_eval"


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
        "Evaluation: objective and metrics, batched rollouts, bag recorder, benchmark "
        "orchestrator, bag analysis (tables, plots) and the paper experiments."
    ),
    license="BSD-3-Clause",
    entry_points={
        "console_scripts": [
            "evaluate = quad_eval.evaluate_cli:main",
            "benchmark = quad_eval.benchmark.cli:main",
            "analyze = quad_eval.analyze_cli:main",
            "experiments = quad_eval.experiments_cli:main",
            "recorder_node = quad_eval.ros.recorder_node:main",
        ],
    },
)
