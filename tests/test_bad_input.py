"""Bad inputs and faults, each of which must end in one line on stderr that
names the field or file, exit status 2, no traceback, and no saved data
lost (the checkpoints, configs and results made beforehand keep their
bytes and still load). Signals are in ``test_signals.py``.

``ISSUE_CASES`` are the cases first listed, ``OWN_CASES`` more of the same
classes; the property tests feed generated text and overrides, and count
the valid and refused ones as Hypothesis events::

    python -m pytest tests/test_bad_input.py --hypothesis-show-statistics
"""

import errno
import hashlib
import json
import os
import struct
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from roledrake.app.checkpoint import claim_checkpoint, load_checkpoint
from roledrake.app.cli import main

QUICK = ["--task", "one_dof", "--no-record", "--quiet", "--episodes", "1",
         "--set", "task.time_limit=0.1"]
ARM = Path(__file__).parent / "data" / "ur_like_description"
UR_CONFIG = str(ARM / "config" / "ur_like.yaml")
UR_URDF = str(ARM / "urdf" / "ur_like.urdf")


def _reseal(data: bytes, edit) -> bytes:
    """A checkpoint whose manifest ``edit(manifest)`` changed in place (or,
    for a str ``edit``, whose manifest text is ``edit``), with its lengths
    and checksum made valid again (a deliberate edit)."""
    _, version, size, payload = struct.unpack_from("<8sIQQ", data)
    if isinstance(edit, str):
        text = edit.encode()
    else:
        manifest = json.loads(data[28:28 + size])
        edit(manifest)
        text = json.dumps(manifest).encode()
    body = (struct.pack("<8sIQQ", data[:8], version, len(text), payload)
            + text + data[28 + size:-32])
    return body + hashlib.sha256(body).digest()


def _set_result(index, key, value):
    return lambda manifest: manifest["results"][index].__setitem__(key,
                                                                   value)


MANIFEST_EDITS = {
    "extra_key": _set_result(0, "extra", 1),
    "missing_key": lambda m: m["results"][0].pop("thf"),
    "results_ints": lambda m: m.__setitem__("results", [1, 2]),
    "q_negative": lambda m: m.__setitem__("q_shape", [-16, -6]),
    "q_float": lambda m: m.__setitem__("q_shape", [16.0, 6]),
    "q_string": lambda m: m.__setitem__("q_shape", "16x6"),
    "scenario_int": lambda m: m.__setitem__("scenario", 5),
    "oes_string": _set_result(0, "oes", "high"),
    "oes_null": _set_result(0, "oes", None),
    "episode_changed": _set_result(0, "episode", 7),
    # Beyond the issue's:
    "done_negative": lambda m: m.__setitem__("episodes_done", -1),
    "done_string": lambda m: m.__setitem__("episodes_done", "1"),
    "done_bool": lambda m: m.__setitem__("episodes_done", True),
    "q_zero": lambda m: m.__setitem__("q_shape", [0, 6]),
    "q_huge": lambda m: m.__setitem__("q_shape", [10 ** 12, 10 ** 12]),
    "q_three": lambda m: m.__setitem__("q_shape", [16, 6, 1]),
    "status_newline": _set_result(0, "status", "reached\nepisode 2"),
    "violations_negative": _set_result(0, "violations", -3),
    "reached_string": _set_result(0, "reached", "yes"),
    "ticks_float": _set_result(0, "ticks", 10.5),
    "scenario_bad_yaml": lambda m: m.__setitem__("scenario", "seed: [1"),
}

# A URDF with its base welded to a `world` link (for base_pose).
WORLD_URDF = Path(UR_URDF).read_text().replace(
    '<robot name="ur_like">',
    '<robot name="ur_like">\n  <link name="world"/>\n'
    '  <joint name="world_base" type="fixed"><parent link="world"/>'
    '<child link="base_link"/><origin xyz="0.6 -0.35 0"/></joint>')
# A URDF whose joints have no actuators.
UNACTUATED_URDF = "\n".join(
    line for line in Path(UR_URDF).read_text().splitlines()
    if "transmission" not in line and "Interface" not in line
    and "actuator" not in line and "<type>" not in line)


# Its run makes the tests that use it slow (the fast tier never builds it).
@pytest.fixture(scope="module")
def d(tmp_path_factory):
    """A folder of saved data (a checkpoint, its run's results) and bad
    inputs."""
    d = tmp_path_factory.mktemp("hardening")
    assert main(["run", *QUICK, "--out", str(d / "out"),
                 "--checkpoint", str(d / "done.ckpt")]) == 0
    good = (d / "done.ckpt").read_bytes()
    for name, edit in MANIFEST_EDITS.items():
        (d / f"{name}.ckpt").write_bytes(_reseal(good, edit))
    (d / "deep_json.ckpt").write_bytes(_reseal(
        good, '{"results": ' + "[" * 100000 + "]" * 100000 + "}"))
    files = {
        "latin1.yaml": "seed: 1  # caf\xe9\n".encode("latin-1"),
        "deep.yaml": ("a: " + "[" * 500 + "]" * 500 + "\n").encode(),
        "deep100.yaml": ("seed: " + "[" * 100 + "1" + "]" * 100).encode(),
        "duplicate.yaml": b"seed: 1\nseed: 2\n",
        "duplicate_section.yaml": (b"learning:\n  discount: 0.5\n"
                                   b"learning:\n  epsilon: 0.2\n"),
        "empty_section.yaml": b"metrics:\n",
        "int_key.yaml": b"1: 2\n",
        "hex.yaml": b"seed: 0x10\n",
        "octal.yaml": b"seed: 0o17\n",
        "comment.yaml": b"# nothing but a comment\n",
        "tabs.yaml": b"learning:\n\tdiscount: 0.5\n",
        "two_documents.yaml": b"seed: 1\n---\nseed: 2\n",
        "alias.yaml": b"fuzzy:\n  force_range: &r [0, 60]\n"
                      b"  position_range: *r\n",
        "merge.yaml": b"learning: &l\n  discount: 0.5\nmetrics:\n  <<: *l\n",
        "top_list.yaml": b"- seed\n- 1\n",
        "top_scalar.yaml": b"5\n",
        "python_tag.yaml": b"seed: !!python/object/apply:os.system [ls]\n",
        "spaced_key.yaml": b"learning:\n  learning rate: 0.5\n",
        "null_item.yaml": b"learning:\n  actions: [0.4, ~]\n",
        "old_octal.yaml": b"seed: 017\n",
        "underscore.yaml": b"episodes: 1_000\n",
        "sexagesimal.yaml": b"episodes: 1:30\n",
        "huge.yaml": b"seed: 1\n" + b"# padding\n" * 200000,
        "garbage.urdf": b"<robot name='x'><link name='a'>\n",
        "model.txt": b"not a model\n",
        "world.urdf": WORLD_URDF.encode(),
        "unactuated.urdf": UNACTUATED_URDF.encode(),
    }
    for name, data in files.items():
        (d / name).write_bytes(data)
    (d / "twin_package").mkdir()   # another folder, the same package name
    (d / "twin_package" / "package.xml").write_bytes(
        (ARM / "package.xml").read_bytes())
    (d / "results").mkdir()
    (d / "results" / "episodes.csv").write_text("kept\n")
    (d / "a_file").write_text("not a folder\n")
    return d


def _snapshot(d: Path):
    return {path: path.read_bytes() for path in d.rglob("*")
            if path.is_file() and not path.name.endswith(".lock")}


def _actions(count):
    return "[" + ", ".join(f"{0.1 + 0.9 * k / count:.6f}"
                           for k in range(count)) + "]"


UR = ["--config", UR_CONFIG]
ISSUE_CASES = [
    ("config", "--config", "{d}/latin1.yaml"), "UTF-8",
    ("config", "--config", "{d}/deep.yaml"), "nested deeper",
    ("run", *QUICK, "--set", "learning.period=1e308"), "learning.period",
    ("config", "--set", "learning.period=1e308"), "learning.period",
    ("run", *QUICK, "--set", "task.panel_mass=1e308"), "task.panel_mass",
    ("run", "--set", "admittance.max_speed=1e155"), "admittance.max_speed",
    ("run", "--set", "admittance.max_force=1e308"), "admittance.max_force",
    ("run", "--set", "task.opening_half_width=1e308"),
    "task.opening_half_width",
    ("run", *QUICK, "--checkpoint", "{d}/extra_key.ckpt", "--resume"),
    "result 0",
    ("run", *QUICK, "--checkpoint", "{d}/missing_key.ckpt", "--resume"),
    "result 0",
    ("run", *QUICK, "--checkpoint", "{d}/results_ints.ckpt", "--resume"),
    "manifest results",
    ("run", *QUICK, "--checkpoint", "{d}/q_negative.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/q_float.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/q_string.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/scenario_int.ckpt", "--resume"),
    "scenario",
    ("run", "--set", "task.arm_model={d}/missing.urdf"), "task.arm_model",
    ("run", "--set", "task.arm_model=file://{d}/missing.urdf"),
    "task.arm_model",
    ("run", "--set", "task.arm_model=package://roledrake/missing.urdf"),
    "task.arm_model",
    ("run", *UR, "--set", "task.model_packages=[]"), "ur_like_description",
    ("run", *UR, "--set", "task.flange_frame=flange"),
    "task.flange_to_panel",
    ("run", *UR, "--set", "task.ik=analytic"), "task.ik",
    ("run", *UR, "--set", "task.base_pose=[5, 5, 0, 0, 0, 0]"),
    "task.start",
    ("run", *QUICK, "--checkpoint", "{d}/results/episodes.csv",
     "--out", "{d}/results"), "--checkpoint",
    ("run", *QUICK, "--checkpoint", "{d}/results", "--out", "{d}/results"),
    "--checkpoint",
    ("run", *QUICK, "--checkpoint", "{d}/oes_string.ckpt", "--resume"),
    "oes",
    ("config", "--config", "{d}/duplicate.yaml"), "duplicate key 'seed'",
    ("config", "--config", "{d}/duplicate_section.yaml"),
    "duplicate key 'learning'",
    ("run", *QUICK, "--set", "seed=1\nepisodes: 7"), "one line",
    ("run", *QUICK, "--out", ""), "--out",
    ("run", *QUICK, "--checkpoint", "{d}/oes_null.ckpt", "--resume"), "oes",
    ("run", *QUICK, "--checkpoint", "{d}/episode_changed.ckpt", "--resume"),
    "episode",
    ("run", "--set", "fuzzy.sets_per_signal=10",
     "--set", f"learning.actions={_actions(3000)}"), "learning.actions",
    ("run", "--set", "visualization.frames_per_second=1e5"),
    "visualization.frames_per_second",
    ("config", "--config", "{d}"), "is a folder",
    ("config", "--config", "{d}/empty_section.yaml"), "metrics: has no value",
    ("config", "--config", "{d}/int_key.yaml"), "key '1'",
    ("config", "--set", "learning.actions=0.4"), "learning.actions",
    ("config", "--config", "{d}/deep100.yaml"), "nested deeper",
    ("config", "--config", "{d}/hex.yaml"), "seed: write numbers in decimal",
    ("config", "--config", "{d}/octal.yaml"), "seed: write numbers in",
]
OWN_CASES = [
    ("config", "--config", "{d}/tabs.yaml"), "line 2",
    ("config", "--config", "{d}/two_documents.yaml"), "more than one",
    ("config", "--config", "{d}/alias.yaml"), "fuzzy.position_range",
    ("config", "--config", "{d}/merge.yaml"), "'<<'",
    ("config", "--config", "{d}/top_list.yaml"), "must be a mapping",
    ("config", "--config", "{d}/top_scalar.yaml"), "must be a mapping",
    ("config", "--config", "{d}/python_tag.yaml"), "python/object",
    ("config", "--config", "{d}/spaced_key.yaml"), "'learning rate'",
    ("config", "--config", "{d}/null_item.yaml"), "learning.actions[1]",
    ("config", "--config", "{d}/old_octal.yaml"), "seed: write numbers",
    ("config", "--config", "{d}/underscore.yaml"), "episodes: write",
    ("config", "--config", "{d}/sexagesimal.yaml"), "episodes: write",
    ("config", "--config", "{d}/huge.yaml"), "huge.yaml",
    ("config", "--config", ""), "--config",
    ("config", "--set", "seed="), "seed: has no value",
    ("config", "--set", ".seed=1"), "field name",
    ("config", "--set", "seed=1_000"), "seed: write numbers",
    ("config", "--set", "task.start=[1, [2]]"), "task.start[1]",
    ("config", "--set", "metrics=0.5"), "metrics: is a section",
    ("config", "--set", "learning={speed: 1}"), "learning.speed",
    ("config", "--set", "seed=[1]"), "seed: must be a single value",
    ("config", "--set", "episodes=100001"), "episodes",
    ("config", "--set", f"learning.actions={_actions(101)}"),
    "learning.actions",
    ("config", "--set", "task.start=[1e300, 0, 1.2]"), "task.start[0]",
    ("config", "--set", "fuzzy.force_range=[0, 1e300]"), "fuzzy.force_range",
    ("config", "--set", "operator.hand_mass=1e300"), "operator.hand_mass",
    ("config", "--set", "metrics.force_scale=1e-300"), "metrics.force_scale",
    ("config", "--set", "task.time_limit=1e308"), "task.time_limit",
    ("config", "--set", "operator.feedback_delay=1e308"),
    "operator.feedback_delay",
    ("config", "--set", "task.tracking_kp=1e308"), "task.tracking_kp",
    ("config", "--set", "task.panel_size=[0.08, 1e308, 1.8]"),
    "task.panel_size[1]",
    ("config", *UR, "--set", "task.model_packages=[{d}/missing]"),
    "task.model_packages[0]",
    ("config", *UR, "--set",
     f"task.model_packages=[{ARM}, {{d}}/twin_package]"),
    "task.model_packages",
    ("config", *UR, "--set", "task.base_frame=no_such_frame"),
    "task.base_frame",
    ("config", *UR, "--set", "task.flange_frame=no_such_frame"),
    "task.flange_frame",
    ("config", *UR, "--set", "task.base_pose=[0, 0, 0, 0, 0]"),
    "task.base_pose",
    ("config", *UR, "--set", "task.base_frame=wrist_1_link"),
    "task.base_frame",
    ("config", *UR, "--set", "task.arm_model={d}/world.urdf"),
    "task.base_pose",
    ("config", *UR, "--set", "task.arm_model={d}/unactuated.urdf"),
    "task.arm_model",
    ("config", "--set", "task.arm_model={d}/garbage.urdf"), "task.arm_model",
    ("config", "--set", "task.arm_model={d}/model.txt"), "task.arm_model",
    ("config", "--set", "task.flange_frame=link_6"), "task.flange_to_panel",
    ("config", "--set", "task.flange_to_panel=[0, 0, 0, 0, 0, 0]"),
    "task.flange_to_panel",
    ("run", *QUICK, "--checkpoint", ""), "--checkpoint",
    ("run", *QUICK, "--episodes", "1_000"), "--episodes",
    ("run", *QUICK, "--seed", "0x10"), "--seed",
    ("run", *QUICK, "--seed", "\u0663"), "--seed",   # an Arabic-Indic 3
    ("run", *QUICK, "--checkpoint", "{d}/results/run.ckpt",
     "--out", "{d}/results"), "inside the output folder",
    ("run", *QUICK, "--checkpoint", "{d}/done_negative.ckpt", "--resume"),
    "episodes_done",
    ("run", *QUICK, "--checkpoint", "{d}/done_string.ckpt", "--resume"),
    "episodes_done",
    ("run", *QUICK, "--checkpoint", "{d}/done_bool.ckpt", "--resume"),
    "episodes_done",
    ("run", *QUICK, "--checkpoint", "{d}/q_zero.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/q_huge.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/q_three.ckpt", "--resume"),
    "q_shape",
    ("run", *QUICK, "--checkpoint", "{d}/status_newline.ckpt", "--resume"),
    "status",
    ("run", *QUICK, "--checkpoint", "{d}/violations_negative.ckpt",
     "--resume"), "violations",
    ("run", *QUICK, "--checkpoint", "{d}/reached_string.ckpt", "--resume"),
    "reached",
    ("run", *QUICK, "--checkpoint", "{d}/ticks_float.ckpt", "--resume"),
    "ticks",
    ("run", *QUICK, "--checkpoint", "{d}/scenario_bad_yaml.ckpt",
     "--resume"), "scenario",
    ("run", *QUICK, "--checkpoint", "{d}/deep_json.ckpt", "--resume"),
    "manifest",
]


def _pairs(flat):
    return [(flat[i], flat[i + 1]) for i in range(0, len(flat), 2)]


CASES = ([("issue", *pair) for pair in _pairs(ISSUE_CASES)]
         + [("own", *pair) for pair in _pairs(OWN_CASES)])


def _check_one_line(code, captured, problem, before, d):
    """The promise: exit 2, one line naming ``problem``, no traceback,
    nothing saved changed."""
    lines = captured.err.strip().splitlines()
    crashed = "Traceback" in captured.err + captured.out
    ok = (code == 2 and len(lines) == 1 and not crashed
          and lines[0].startswith("roledrake: error: ")
          and problem in lines[0])
    assert _snapshot(d) == before
    assert ok, (code, captured.err[-2000:])
    load_checkpoint(d / "done.ckpt")


@pytest.mark.slow
@pytest.mark.parametrize("kind, argv, problem", CASES,
                         ids=[f"{k}{i}:{p[:30]}" for i, (k, _, p)
                              in enumerate(CASES)])
def test_a_bad_input_is_one_line_exit_2_and_loses_nothing(
        d, capsys, kind, argv, problem):
    argv = [arg.replace("{d}", str(d)) for arg in argv]
    before = _snapshot(d)
    code = main(argv)
    _check_one_line(code, capsys.readouterr(), problem, before, d)


@pytest.mark.slow
def test_a_second_run_on_a_checkpoint_in_use_is_refused(d, capsys):
    before = _snapshot(d)
    with claim_checkpoint(d / "done.ckpt"):   # as a running run holds it
        code = main(["run", *QUICK, "--episodes", "3", "--checkpoint",
                     str(d / "done.ckpt"), "--resume", "--out",
                     str(d / "second")])
    _check_one_line(code, capsys.readouterr(), "in use", before, d)


@pytest.mark.slow
def test_a_full_disk_names_the_file(d, capsys, monkeypatch):
    before = _snapshot(d)

    def full(handle):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr("roledrake.output.io.os.fsync", full)
    code = main(["run", *QUICK, "--out", str(d / "full")])
    monkeypatch.undo()
    _check_one_line(code, capsys.readouterr(),
                    "episodes.csv': No space left", before, d)


@pytest.mark.slow
def test_a_comment_only_or_empty_file_is_refused(d, capsys):
    # Issue 26: a config given but holding no settings is most likely a
    # mistake (the wrong file, /dev/null); "{}" means the defaults.
    (d / "empty.yaml").write_text("")
    for name in ("comment.yaml", "empty.yaml"):
        before = _snapshot(d)
        code = main(["config", "--config", str(d / name)])
        _check_one_line(code, capsys.readouterr(),
                        f"{name}: has no settings", before, d)


@pytest.mark.slow
@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow,
                                 HealthCheck.function_scoped_fixture])
@given(st.one_of(st.binary(max_size=200), st.text(max_size=200).map(
    str.encode), st.recursive(
        st.one_of(st.none(), st.booleans(), st.integers(), st.floats(),
                  st.text(max_size=10)),
        lambda inner: st.one_of(st.lists(inner, max_size=4),
                                st.dictionaries(st.text(max_size=8), inner,
                                                max_size=4)),
        max_leaves=20).map(lambda data: json.dumps(
            {"learning": data}).encode())))
def test_any_config_text_is_accepted_or_one_line(d, capsys, data):
    path = d / "generated.yaml"
    path.write_bytes(data)
    code = main(["config", "--config", str(path)])
    captured = capsys.readouterr()
    assert code in (0, 2) and "Traceback" not in captured.err
    # Valid: the defaults, or a value.
    event("accepted" if code == 0 else "refused in one line")
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and "generated.yaml" in lines[0], captured.err
    path.unlink()


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow,
                                 HealthCheck.function_scoped_fixture])
@given(st.sampled_from(["seed", "learning.actions", "task.start",
                        "metrics.w1", "task.arm_model", "fuzzy",
                        "learning.period", "task.base_pose"]),
       st.text(max_size=40))
def test_any_override_is_accepted_or_one_line(capsys, field, value):
    code = main(["config", "--set", f"{field}={value}"])
    captured = capsys.readouterr()
    assert code in (0, 2) and "Traceback" not in captured.err
    event("accepted" if code == 0 else "refused in one line")
    if code == 2:
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1, captured.err
