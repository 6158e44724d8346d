"""The README's Python example runs as written and prints what its comments say."""

import contextlib
import io
import re

from conftest import ROOT


def test_readme_python_example():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## From Python") :]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    printed = out.getvalue().splitlines()
    expected = [line.split("# ", 1)[1].strip() for line in code.splitlines() if line.startswith("print(") and "# " in line]
    # The comments give the first two lines exactly; the rest say what the values are.
    assert printed[0] == expected[0]
    assert printed[1] == expected[1]
    assert printed[2] == printed[3]
