"""MkDocs hook: pages generated from the code, so that they cannot drift from it.

``<!-- sphflow:configuration -->`` becomes the configuration reference
(``sphflow.config_reference``: the schema's descriptions and the composed defaults);
``<!-- sphflow:commands -->`` becomes each command's ``--help``.
"""

import subprocess
import sys

COMMANDS = (("sphflow", ["-m", "sphflow", "--help"]),
            ("sphflow-validate", ["-m", "sphflow.validation", "--help"]),
            ("sphflow-analyze", ["-m", "sphflow.analysis", "--help"]),
            ("sphflow-bench", ["-m", "sphflow.bench", "--help"]))


def _commands():
    out = []
    for name, args in COMMANDS:
        text = subprocess.run([sys.executable, *args], capture_output=True, text=True,
                              check=True).stdout.rstrip()
        out += [f"## `{name}`", "", "```text", text, "```", ""]
    return "\n".join(out)


def on_page_markdown(markdown, page, config, files):
    if "<!-- sphflow:configuration -->" in markdown:
        from sphflow.config_reference import markdown as reference

        markdown = markdown.replace("<!-- sphflow:configuration -->", reference())
    if "<!-- sphflow:commands -->" in markdown:
        markdown = markdown.replace("<!-- sphflow:commands -->", _commands())
    return markdown
