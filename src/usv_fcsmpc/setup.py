"""Build script of the usv_fcsmpc ament_python package (colcon and pip)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "usv_fcsmpc"

# Console scripts that `ros2 run usv_fcsmpc <name>` finds; each is a thin main() in a *_node.py module.
CONSOLE_SCRIPTS: list[str] = [
    "fcsmpc_node = usv_fcsmpc.fcsmpc_node:main",
]

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={"": ["*.yaml", "*.json"]},
    include_package_data=True,
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
        ("share/" + PACKAGE + "/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="usv-cas maintainers",
    maintainer_email="maintainers@usv-cas.org",
    description="Finite-control-set MPC collision avoidance (Sun et al. 2018, Sect. V); the fcsmpc node and timing benchmark.",
    license="Apache-2.0",
    entry_points={"console_scripts": CONSOLE_SCRIPTS},
)
