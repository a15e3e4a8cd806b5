"""The command line's own help: bare ``graspidx`` and ``graspidx help`` list every command,
``graspidx help CMD`` is ``CMD --help``, every option of ``plan`` has a help text, and
``--top 0`` is refused with one error line."""

import contextlib
import io

import pytest

from graspidx.cli import build_parser, main

COMMANDS = ("plan", "plan-many", "reproduce", "simulate", "execute", "help")


def run(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # --help and usage errors exit through argparse
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("argv", [(), ("help",)])
def test_the_overview_lists_every_command(argv):
    code, out, err = run(*argv)
    assert code == 0 and err == ""
    for name in COMMANDS:
        assert f"    {name}" in out, (name, out)


@pytest.mark.parametrize("name", [c for c in COMMANDS if c != "help"])
def test_help_of_a_command_is_its_own_help(name):
    code, out, _ = run("help", name)
    code_h, out_h, _ = run(name, "--help")
    assert code == 0 and code_h == 0
    assert out == out_h and out.startswith(f"usage: graspidx {name}")


def test_help_of_an_unknown_command_is_one_error_line():
    code, out, err = run("help", "nonsense")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("error: ") and "nonsense" in err


def test_every_plan_option_has_a_help_text():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    plan = sub.choices["plan"]  # type: ignore[attr-defined]
    missing = [a.option_strings for a in plan._actions if a.option_strings and not a.help]
    assert missing == []


@pytest.mark.parametrize("top", ["0", "-1"])
def test_plan_refuses_a_top_below_one(top):
    code, out, err = run("plan", "--top", top)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--top" in err


def test_plot_says_when_it_changes_the_search(tmp_path):
    code, out, err = run("plan", "--plot", str(tmp_path))
    assert code == 0
    assert 'note: --plot keeps every candidate for the composite plot (keep="all"' in err
    assert err.count("\n") == 1, err
