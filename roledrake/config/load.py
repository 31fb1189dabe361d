"""Reading and writing a :class:`~roledrake.config.schema.Scenario` as YAML.

:func:`load_scenario` is strict: unknown keys and wrong types are refused by
Drake's typed loader, then :func:`~roledrake.config.validation.validate` refuses
values out of range, each error naming the field, before anything is built.
"""

import copy
import re
from pathlib import Path
from typing import List, Optional, Sequence, Tuple, Union

import yaml
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from roledrake.config.document import (MAX_TEXT_BYTES, TagTolerantLoader,
                                       decode_text, read_document)
from roledrake.config.schema import (TASKS, ConfigError, Scenario,
                                     default_scenario)
from roledrake.config.validation import validate

_UNTAGGED_MAPPING = yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG
_FIELD_PATH = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def _override_yaml(key: str, value: str) -> str:
    """Turns ``a.b=value`` into a YAML document that sets only that key."""
    if not _FIELD_PATH.fullmatch(key):
        raise ConfigError(f"override {key[:60]!r}: expected a field name "
                          f"like learning.discount")
    parts = key.split(".")
    lines = ["  " * depth + part + ":" for depth, part in enumerate(parts)]
    lines[-1] += " " + value
    return "\n".join(lines) + "\n"


def _load_typed(data: str, defaults: Scenario) -> Scenario:
    """Drake's typed load of ``data`` over ``defaults``, an untagged
    ``task:`` mapping read as the task of ``defaults``."""
    return yaml_load_typed(schema=Scenario, data=_task_tagged(data, defaults),
                           defaults=defaults)


def _task_tagged(data: str, defaults: Scenario) -> str:
    """``data`` with an untagged ``task:`` mapping tagged as the task of
    ``defaults``: the typed loader reads an untagged one as the first task
    type (the arm) whatever the defaults, so ``--task one_dof`` with a file
    or ``--set`` setting ``task.settle_time`` would silently become an arm
    scenario."""
    root = yaml.compose(data, Loader=TagTolerantLoader)
    if not isinstance(root, yaml.MappingNode):
        return data
    for key, value in root.value:
        if (key.value == "task" and isinstance(value, yaml.MappingNode)
                and value.tag == _UNTAGGED_MAPPING):
            value.tag = f"!{type(defaults.task).__name__}"
            return yaml.serialize(root)
    return data


def _load(data: str, defaults: Scenario, origin: str,
          empty_ok: bool = True) -> Scenario:
    if read_document(data, defaults, origin) is None:
        if not empty_ok:   # a file given but empty is likely a mistake
            raise ConfigError(
                f"{origin}: has no settings (it is empty or holds only "
                f"comments); leave the file out to use the defaults, or "
                f"write '{{}}' to mean them")
        return copy.deepcopy(defaults)  # empty text changes nothing
    try:
        return _load_typed(data, defaults)
    except Exception as error:  # yaml_load_typed raises several types.
        located = _locate_error(data, defaults)
        raise ConfigError(f"{origin}: {located or _one_line(error)}"
                          ) from None


def _one_line(error: Exception) -> str:
    """The first line of a loader's message, plus its line number."""
    lines = [line.strip() for line in str(error).splitlines() if line.strip()]
    if not lines:
        return repr(error)
    where = next((line for line in lines[1:] if ", line " in line), "")
    where = where[where.index("line "):].rstrip(":") if where else ""
    first = lines[0] if len(lines[0]) <= 200 else lines[0][:197] + "..."
    return first + (f" ({where})" if where else "")


def _leaves(data, prefix=""):
    if isinstance(data, dict):
        for key, value in data.items():
            if key != "__tag__":
                yield from _leaves(value, f"{prefix}{key}.")
    else:
        yield prefix[:-1], data


def override_items(document: dict) -> List[Tuple[str, str]]:
    """Each leaf of a scenario document (YAML read as plain data) as its
    dotted field and its value as YAML text, in the document's order:
    what ``--set field=text`` would set."""
    items = []
    for field, value in _leaves(document):
        text = yaml.safe_dump(value, default_flow_style=True).strip()
        items.append((field, text.removesuffix("...").strip()))
    return items


def _locate_error(data: str, defaults: Scenario) -> Optional[str]:
    """``"field: message"`` for the first value the typed loader refuses,
    found by loading each leaf of ``data`` alone; None if none fails."""
    try:
        document = yaml.load(data, Loader=TagTolerantLoader)
    except yaml.YAMLError:
        return None
    if not isinstance(document, dict):
        return None
    task = document.get("task")
    tags = {cls.__name__: cls for cls in TASKS.values()}
    if isinstance(task, dict) and task.get("__tag__") in tags:
        defaults = Scenario(task=tags[task["__tag__"]]())
    for field, text in override_items(document):
        try:
            _load_typed(_override_yaml(field, text), defaults)
        except Exception as error:  # the same loader errors as above
            return f"{field}: {_one_line(error)}"
    return None


def load_scenario(path: Optional[Union[str, Path]] = None,
                  overrides: Sequence[str] = (),
                  task: Optional[str] = None,
                  base: Optional[Scenario] = None) -> Scenario:
    """Loads, overrides and validates a scenario.

    Args:
        path: YAML file; keys it omits keep their defaults. A file with
            no settings (empty, comments only, ``/dev/null``) is refused;
            ``{}`` means "the defaults".
        overrides: ``field.sub=value`` strings applied after the file, the
            value parsed as YAML (``learning.actions=[0.2, 0.5, 1.0]``).
        task: start from this task's defaults ("arm" or "one_dof"); a
            ``task: !OneDofTaskConfig`` tag in the file also selects it.
        base: start from this scenario instead (e.g. a checkpoint's).

    Raises:
        ConfigError: naming the offending field.
    """
    scenario = (copy.deepcopy(base) if base is not None
                else default_scenario(task or "arm"))
    if path is not None:
        scenario = _load(_read_file(Path(path)), scenario, str(path),
                         empty_ok=False)
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep:
            raise ConfigError(f"override {item[:60]!r}: expected "
                              f"field=value")
        if "\n" in value or "\r" in value:
            raise ConfigError(f"override {key.strip()[:60]}: the value must "
                              f"be one line")
        scenario = _load(_override_yaml(key.strip(), value.strip()),
                         scenario, "--set")
    validate(scenario)
    return scenario


def _read_file(path: Path) -> str:
    """The text of a scenario file, every failure naming the file."""
    origin = f"config file {str(path)!r}"
    if not str(path):
        raise ConfigError("config file: the path is empty")
    if path.is_dir():
        raise ConfigError(f"{origin}: is a folder, not a file")
    if not path.exists():
        raise ConfigError(f"{origin}: does not exist")
    try:
        with path.open("rb") as stream:
            data = stream.read(MAX_TEXT_BYTES + 1)
    except OSError as error:
        raise ConfigError(f"{origin}: cannot be read "
                          f"({error.strerror or error})") from None
    return decode_text(data, origin)


def load_scenario_text(text: str, origin: str = "scenario") -> Scenario:
    """Reads and validates a scenario from YAML text (e.g. from
    :func:`dump_scenario`); ``origin`` names it in errors."""
    scenario = _load(text, default_scenario("arm"), origin)
    validate(scenario)
    return scenario


def dump_scenario(scenario: Scenario) -> str:
    """The scenario as YAML that :func:`load_scenario` reads back."""
    return yaml_dump_typed(scenario)
