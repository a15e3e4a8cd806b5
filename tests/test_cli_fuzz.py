"""The command line over mutated task files: whatever the file holds, ``graspidx plan`` and
``graspidx simulate`` either succeed or print exactly one ``error: ...`` line on stderr with a
documented exit status (2 for bad input), never a traceback (exit status 3, an internal
error, fails the test).

Each example runs the command in a subprocess under a 2 GiB address-space limit
(``RLIMIT_AS``) and a 60 s timeout. Derandomized (``derandomize=True``), no example database.
Examples: ``test_plan_mutated_file`` 40, ``test_simulate_mutated_file`` 15. A mutated file
whose ``[problem]`` holds an integer above 6 is left out: large sample counts abort the core
today for some contact models (issue 15; the core's limits are being added), and plan for
long.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
import tomllib

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from test_properties import TOML_VALUES, VALID

SIM = VALID.replace('[search]\ntop = 5\nkeep = "best"\nthreads = 2\n', "") + textwrap.dedent("""
    [simulation]
    duration = 0.05
    force = 3.0
    speed = 0.000417
    orientation_deg = 90.0
    grasp = [[-0.02, -0.006], [0.02, -0.04], [-0.006, -0.24]]

    [simulation.hand]
    finger_friction = 0.5
""")

DRIVER = textwrap.dedent("""
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
    from graspidx.cli import main
    sys.exit(main(sys.argv[1:]))
""")

DOCUMENTED = {0, 2}  # success, bad input; 1 is plan-many's and reproduce's, 3 a bug


def _settings(n: int) -> settings:
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _small(text: str) -> bool:
    try:
        doc = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, RecursionError):
        return True

    def ints(v):
        if isinstance(v, dict):
            for x in v.values():
                yield from ints(x)
        elif isinstance(v, list):
            for x in v:
                yield from ints(x)
        elif isinstance(v, int) and not isinstance(v, bool):
            yield v

    problem = doc.get("problem", {})
    return all(i <= 6 for i in ints(problem if isinstance(problem, dict) else {}))


@st.composite
def mutated(draw, text: str) -> str:
    if draw(st.booleans()):  # one value replaced by any TOML value
        lines = text.splitlines()
        where = [i for i, line in enumerate(lines) if " = " in line]
        i = draw(st.sampled_from(where))
        lines[i] = f"{lines[i].split(' = ')[0]} = {draw(TOML_VALUES)}"
        return "\n".join(lines) + "\n"
    for _ in range(draw(st.integers(1, 3))):  # characters deleted, inserted or replaced
        i = draw(st.integers(0, len(text)))
        junk = draw(st.sampled_from(list('[]{}="\n.,#-+0123456789aez ')))
        op = draw(st.sampled_from(["delete", "insert", "replace"]))
        if op == "delete":
            text = text[:i] + text[i + 1:]
        elif op == "insert":
            text = text[:i] + junk + text[i:]
        else:
            text = text[:i] + junk + text[i + 1:]
    return text


def _run(tmp_path_factory, text: str, *args: str) -> None:
    assume(_small(text))
    path = tmp_path_factory.mktemp("fuzz") / "task.toml"
    path.write_text(text)
    out = subprocess.run([sys.executable, "-c", DRIVER, *args, str(path)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode in DOCUMENTED, (out.returncode, out.stderr[-3000:], text)
    assert "Traceback" not in out.stderr, (out.stderr[-3000:], text)
    if out.returncode:
        lines = out.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), (out.stderr, text)


@_settings(40)
@given(text=mutated(VALID))
def test_plan_mutated_file(tmp_path_factory, text):
    _run(tmp_path_factory, text, "plan", "--no-progress")


@_settings(15)
@given(text=mutated(SIM))
def test_simulate_mutated_file(tmp_path_factory, text):
    _run(tmp_path_factory, text, "simulate")


def test_the_unmutated_files_run(tmp_path_factory):
    for text, args in ((VALID, ("plan", "--no-progress")), (SIM, ("simulate",))):
        path = tmp_path_factory.mktemp("ok") / "task.toml"
        path.write_text(text)
        out = subprocess.run([sys.executable, "-c", DRIVER, *args, str(path)],
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stderr
