"""The README's two commands come first and CI runs the README's test command."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _commands():
    text = (ROOT / "README.md").read_text()
    blocks = text.split("```bash")[1:3]
    return [b.split("```")[0].strip().splitlines()[-1] for b in blocks]


def test_two_commands_first():
    main_job, tests = _commands()
    assert "paminsa report" in main_job and main_job.startswith("python3 -m venv")
    assert "pytest" in tests and tests.startswith("python3 -m venv")


def test_ci_runs_the_readme_commands():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    main_job, tests = _commands()
    assert tests in ci and main_job in ci
