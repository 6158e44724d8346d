"""The README's Python example and the package's doctest run as written."""

import contextlib
import doctest
import io
import re

import evoi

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


def test_package_doctest():
    result = doctest.testmod(evoi)
    assert result.attempted > 0 and result.failed == 0
