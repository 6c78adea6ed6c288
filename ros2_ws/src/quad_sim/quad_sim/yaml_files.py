"""Reading the project's YAML input files (vehicles, gain sets) one way: YAML 1.2 numbers, and
a syntax error reported in one line naming the file and the place."""

import re
from pathlib import Path

import yaml


class Yaml12FloatLoader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats without a dot (`1e-9`, `2e1`) as numbers:
    PyYAML follows YAML 1.1 and reads them as text. Quoted scalars stay text."""


Yaml12FloatLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml_file(path: str | Path, what: str):
    """The data of YAML file PATH; ValueError "WHAT 'PATH': not valid YAML (line L, column C:
    problem)" on a syntax error."""
    path = Path(path)
    try:
        return yaml.load(path.read_text(), Loader=Yaml12FloatLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ValueError(f"{what} '{path}': not valid YAML ({where}{problem})") from None
