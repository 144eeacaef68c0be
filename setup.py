"""Install script of baxter_dac (ament_python; also installs with pip)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "baxter_dac"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["baxter_model", "baxter_model.*", "baxter_sim", "baxter_sim.*", "baxter_dac",
                                    "baxter_dac.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
        (f"share/{PACKAGE}/layouts", glob("layouts/*")),
        (f"share/{PACKAGE}/moveit", glob("moveit/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="baxter_dac developers",
    maintainer_email="dev@baxter-dac.example.com",
    description="Decentralized adaptive control of the Baxter right arm (ROS 2 Jazzy).",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "baxter-dac = baxter_dac.cli:main",
            "sim = baxter_sim.sim_node:main",
            "controller = baxter_dac.ros.controller_node:main",
            "trajectory = baxter_dac.ros.trajectory_node:main",
            "recorder = baxter_dac.recording.recorder_node:main",
            "state_publisher = baxter_model.ros.state_publisher:main",
            "live_view = baxter_dac.ros.live_view:main",
        ],
    },
)
