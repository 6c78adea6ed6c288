"""Command-line options generated from config dataclasses (training/train_rl.py's PPOConfig,
ScheduleConfig and CurriculumConfig options), so a new config field gets its option, type and
help without a hand-written copy that can drift.

Rules, per field of the dataclass:

* option ``--<prefix><field-name>`` (underscores become dashes), or ``metadata["cli"]`` when the
  field sets it; ``metadata["cli"] = None`` gives the field no option;
* a field in seconds (name ending ``_s``) is given in minutes: ``time_budget_s`` is
  ``--time-budget-min``, and the value must be a positive number;
* the type comes from the annotation: ``bool`` is ``0`` / ``1`` (or, with
  ``metadata["flag"] = True``, a switch without a value that sets True), ``tuple[int, ...]`` a
  comma-separated list (``128,128``), ``int``, ``float`` and ``str`` as such, ``X | None`` as
  ``X``; ``metadata["choices"]`` restricts the values and ``metadata["type"]`` (an argparse
  ``type=`` callable) checks and converts the text;
* the default is None, meaning "keep the named config's value" (``add_config_options(...,
  defaults=CONFIG)`` names CONFIG's values in the help);
* the help text is ``metadata["help"]`` or else the field's attribute docstring (the string
  literal under the field in the class body, or in a dataclass it inherits from).
"""

import argparse
import ast
import dataclasses
import inspect
import math
import re
import textwrap
import types
import typing
from dataclasses import dataclass


@dataclass(frozen=True)
class ConfigOption:
    """One generated option: --flag sets `field` of the `section` config."""

    flag: str
    dest: str
    section: str
    field: str
    kind: str
    """'bool', 'flag', 'int_tuple', 'int', 'float' or 'str'."""
    choices: tuple | None
    help: str
    scale: float = 1.0
    """Config value = command-line value * scale (60 for minutes -> seconds)."""
    parse: object = None
    """argparse `type=` callable of the option (metadata["type"]); None: from the kind."""

    def to_config(self, value):
        if self.kind in ("bool", "flag"):
            return bool(value)
        return value * self.scale if self.scale != 1.0 else value


def field_docs(cls) -> dict[str, str]:
    """{field: attribute docstring} of a dataclass and the dataclasses it inherits from, from
    their source (empty when unavailable); a subclass's docstring wins."""
    docs = {}
    for klass in reversed(cls.__mro__):
        if dataclasses.is_dataclass(klass):
            docs.update(_own_field_docs(klass))
    return docs


def _own_field_docs(cls) -> dict[str, str]:
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    except (OSError, TypeError, SyntaxError):
        return {}
    body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
    docs = {}
    for node, nxt in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(nxt, ast.Expr)
            and isinstance(nxt.value, ast.Constant)
            and isinstance(nxt.value.value, str)
        ):
            docs[node.target.id] = " ".join(nxt.value.value.split())
    return docs


def _kind(annotation, where: str) -> str:
    if isinstance(annotation, types.UnionType) or typing.get_origin(annotation) is typing.Union:
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) != 1:
            raise TypeError(f"{where}: no command-line form for the type {annotation}")
        annotation = args[0]
    if annotation is bool:
        return "bool"
    if annotation in (int, float, str):
        return annotation.__name__
    if typing.get_origin(annotation) is tuple and typing.get_args(annotation) == (int, ...):
        return "int_tuple"
    raise TypeError(f"{where}: no command-line form for the type {annotation}")


def config_options(cls, section: str, prefix: str = "") -> list[ConfigOption]:
    """The options of dataclass `cls`, whose values go to config section `section`."""
    hints = typing.get_type_hints(cls)
    docs = field_docs(cls)
    out = []
    for f in dataclasses.fields(cls):
        name = f.metadata.get("cli", prefix + f.name.replace("_", "-"))
        if name is None:
            continue
        scale = 1.0
        help_text = f.metadata.get("help", docs.get(f.name, ""))
        if f.name.endswith("_s") and "cli" not in f.metadata:
            name = prefix + f.name[:-2].replace("_", "-") + "-min"
            scale = 60.0
            help_text = f"{help_text} Given in minutes.".strip()
        kind = _kind(hints[f.name], f"{cls.__name__}.{f.name}")
        if kind == "bool" and f.metadata.get("flag"):
            kind = "flag"
        out.append(
            ConfigOption(
                flag="--" + name,
                dest=name.replace("-", "_"),
                section=section,
                field=f.name,
                kind=kind,
                choices=tuple(f.metadata["choices"]) if "choices" in f.metadata else None,
                help=help_text,
                scale=scale,
                parse=f.metadata.get("type"),
            )
        )
    return out


def _int_tuple(text: str) -> tuple[int, ...]:
    try:
        values = tuple(int(x) for x in text.split(","))
    except ValueError:
        values = ()
    if not values:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers such as 128,128, got '{text}'"
        )
    return values


_TYPES = {"bool": int, "int_tuple": _int_tuple, "int": int, "float": float, "str": str}


def add_config_options(
    parser: argparse.ArgumentParser,
    options: list[ConfigOption],
    title: str | None = None,
    defaults=None,
) -> None:
    """Add `options` to `parser` (in an argument group when `title` is given), default None;
    DEFAULTS (a config of the section) puts its values in the help texts."""
    group = parser.add_argument_group(title) if title else parser
    for opt in options:
        help_text = opt.help.replace("%", "%%")
        if defaults is not None and opt.kind != "flag":
            value = getattr(defaults, opt.field)
            if value is not None and opt.scale != 1.0:
                value = value / opt.scale
            shown = "none" if value is None else _show(value)
            help_text = f"{help_text} (default: {shown})".strip()
        if opt.kind == "flag":
            group.add_argument(
                opt.flag,
                action="store_const",
                const=True,
                default=None,
                dest=opt.dest,
                help=help_text,
            )
            continue
        kwargs = {
            "type": opt.parse or _TYPES[opt.kind],
            "default": None,
            "dest": opt.dest,
            "help": help_text,
        }
        if opt.kind == "bool":
            kwargs["choices"] = [0, 1]
            kwargs["metavar"] = "{0,1}"
        elif opt.choices is not None:
            kwargs["choices"] = list(opt.choices)
        elif opt.kind == "int_tuple":
            kwargs["metavar"] = "N[,N...]"
        group.add_argument(opt.flag, **kwargs)


def check_config_args(parser: argparse.ArgumentParser, args, options: list[ConfigOption]):
    """Usage errors the types cannot express: minutes must be positive and finite."""
    for opt in options:
        value = getattr(args, opt.dest)
        if opt.scale != 1.0 and value is not None and not (math.isfinite(value) and value > 0):
            parser.error(f"{opt.flag} must be positive, got {value}")


def config_overrides(args, options: list[ConfigOption]) -> dict[str, dict]:
    """{section: {field: config value}} of the options given on the command line."""
    out: dict[str, dict] = {}
    for opt in options:
        value = getattr(args, opt.dest)
        if value is not None:
            out.setdefault(opt.section, {})[opt.field] = opt.to_config(value)
    return out


def name_given_options(message: str, args, options: list[ConfigOption]) -> str:
    """`message` (a config's ValueError) plus the given options whose field it names."""
    given = [
        f"{opt.flag} {_show(getattr(args, opt.dest))}"
        for opt in options
        if getattr(args, opt.dest) is not None
        and re.search(rf"\b{re.escape(opt.field)}\b", message)
    ]
    return f"{message} (from {', '.join(given)})" if given else message


def _show(value) -> str:
    return ",".join(map(str, value)) if isinstance(value, tuple) else str(value)
