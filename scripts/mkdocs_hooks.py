"""MkDocs hooks (mkdocs.yml ``hooks:``): the README is the site's home page.

- ``index.md`` is generated from README.md, so the two never differ; the README's links are
  written from the repository root (``docs/serve.md``), so they are re-pointed into docs/.
- A link from any page to a repository file outside docs/ (``benchmarks/dispersion.json``) has
  no page on the site: it becomes the file's path as code text, so that ``mkdocs build --strict``
  passes while the markdown keeps working where it is read in the repository. A link to a file
  that does not exist is left alone, for mkdocs to report.
"""

from __future__ import annotations

import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[1]
README = "README.md"
LINK = re.compile(
    r"(?P<bang>!?)\[(?P<text>[^\]\n]*)\]\((?P<target>[^)\s]+)(?P<title>\s+\"[^\"]*\")?\)"
)


def on_files(files, config):
    readme = (ROOT / README).read_text(encoding="utf-8")
    files.append(File.generated(config, "index.md", content=readme))
    return files


def _rewrite(markdown: str, base: str, page_dir: str) -> str:
    """Re-point the relative links of a page read from ``base`` (a folder of the repository,
    posix, "" for the root) and shown from ``page_dir`` (a folder under docs/)."""

    def one(m: re.Match) -> str:
        target = m["target"]
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:|^#|^/", target):
            return m[0]
        path, hash_, fragment = target.partition("#")
        resolved = posixpath.normpath(posixpath.join(base, path))
        if resolved == "docs" or resolved.startswith("docs/"):
            new = posixpath.relpath(resolved, posixpath.join("docs", page_dir) or ".")
            title = m["title"] or ""
            return f"{m['bang']}[{m['text']}]({new}{hash_}{fragment}{title})"
        if (ROOT / resolved).exists() and not m["bang"]:
            return (
                f"`{resolved}`"
                if m["text"] in (path, resolved, f"`{resolved}`")
                else (f"{m['text']} (`{resolved}`)")
            )
        return m[0]

    return LINK.sub(one, markdown)


def on_page_markdown(markdown, page, config, files):
    src = page.file.src_uri
    page_dir = posixpath.dirname(src)
    base = "" if src == "index.md" else posixpath.join("docs", page_dir)
    return _rewrite(markdown, base, page_dir)
