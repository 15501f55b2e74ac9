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


def test_api_tour_runs(tmp_path, monkeypatch):
    """The README's Python snippets, run in order in one namespace (they are the API tour)."""
    text = (ROOT / "README.md").read_text()
    snippets = [block.split("```")[0] for block in text.split("```python")[1:]]
    assert len(snippets) >= 5
    monkeypatch.chdir(tmp_path)  # the viewer snippet writes its page here
    namespace: dict = {}
    for code in snippets:
        exec(compile(code, "README.md", "exec"), namespace)
    assert (tmp_path / "paminsa.html").stat().st_size > 0
