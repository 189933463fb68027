"""Pieces of the static HTML reports (study report, run comparison): one stylesheet, tables,
figures, number formatting, and Figure -> PNG. Every file a page names is given by a path
relative to the page, so a report directory can be moved or archived whole.

    write_page(out / "report.html", "title", [heading("Results"), table(header, rows)])
"""
from __future__ import annotations

import html
import json
import math
import os
from pathlib import Path

from cagebench.core.atomic import write_text
from cagebench.core.render import save_figure as _save_figure

STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px auto; max-width: 1320px; color: #1d232a; padding: 0 16px; }
h1 { font-size: 22px; margin-bottom: 4px; } h2 { font-size: 18px; margin-top: 28px; border-bottom: 1px solid #ccd; }
table { border-collapse: collapse; font-size: 12.5px; margin: 8px 0; }
th, td { border: 1px solid #d4d8de; padding: 3px 7px; text-align: right; white-space: nowrap; }
th { background: #eef1f5; } td.text, th.text { text-align: left; }
td.text { white-space: normal; max-width: 460px; }
tr.best td { background: #e3f4e1; } tr.worst td { background: #fbe4e1; } tr.failed td { color: #a33; }
.scroll { overflow-x: auto; } .muted { color: #667; } .pair { display: flex; gap: 16px; flex-wrap: wrap; }
.pair > div { flex: 1 1 600px; } figure { margin: 8px 0; } figcaption { color: #556; font-size: 12.5px; }
img { max-width: 100%; border: 1px solid #e1e4e8; }
iframe { width: 100%; height: 620px; border: 1px solid #c9ced6; }
pre { background: #f6f8fa; padding: 8px; font-size: 12px; max-height: 420px; overflow: auto; }
nav a { margin-right: 14px; }
"""


class Raw(str):
    """A table cell that is HTML already (a link), inserted as it is."""


def esc(text) -> str:
    return html.escape(str(text), quote=True)


def fmt(value) -> str:
    """A table cell: numbers to 4 significant figures (whole numbers from 10⁴ on), lists
    joined, None as a dash."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:.0f}" if 1e4 <= abs(value) < 1e9 else f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(fmt(v) for v in value) + ")"
    return str(value)


def is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def table(header, rows, row_classes=None) -> str:
    """An HTML table of cells (formatted with ``fmt``; numbers right-aligned, text left)."""
    def cell(tag, v):
        cls = "" if is_number(v) else ' class="text"'
        return f"<{tag}{cls}>{v if isinstance(v, Raw) else esc(fmt(v))}</{tag}>"

    head = "".join(f'<th class="text">{esc(h)}</th>' for h in header)
    body = []
    for k, r in enumerate(rows):
        cls = (row_classes or {}).get(k)
        body.append(f'<tr{f" class={chr(34)}{cls}{chr(34)}" if cls else ""}>'
                    + "".join(cell("td", v) for v in r) + "</tr>")
    return f'<div class="scroll"><table><tr>{head}</tr>{"".join(body)}</table></div>'


def heading(text: str, anchor: str | None = None) -> str:
    return f'<h2 id="{esc(anchor)}">{esc(text)}</h2>' if anchor else f"<h2>{esc(text)}</h2>"


def relative(path, page_dir) -> str:
    """``path`` relative to the page's directory, with forward slashes (a URL path)."""
    return Path(os.path.relpath(Path(path).resolve(), Path(page_dir).resolve())).as_posix()


def figure(path, page_dir, caption: str = "") -> str:
    """An image (path relative to the page), linked to itself, with a caption."""
    src = esc(relative(path, page_dir))
    cap = f"<figcaption>{esc(caption)}</figcaption>" if caption else ""
    alt = esc(caption or Path(path).name)
    return f'<figure><a href="{src}"><img src="{src}" alt="{alt}"></a>{cap}</figure>'


def link(path, page_dir, text: str | None = None) -> Raw:
    return Raw(f'<a href="{esc(relative(path, page_dir))}">{esc(text or Path(path).name)}</a>')


def json_block(data) -> str:
    return f"<pre>{esc(json.dumps(data, indent=1, sort_keys=True, default=str))}</pre>"


def write_page(path, title: str, parts, subtitle: str = "") -> Path:
    """Write the page (atomically): a title, an optional subtitle line and the HTML parts."""
    sub = f'<p class="muted">{esc(subtitle)}</p>' if subtitle else ""
    text = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>'
            f"<style>{STYLE}</style></head><body>\n<h1>{esc(title)}</h1>{sub}\n"
            + "\n".join(parts) + "\n</body></html>\n")
    write_text(Path(path), text)
    return Path(path)


def save_figure(fig, path, dpi: int = 100) -> Path:
    """A matplotlib Figure as PNG, written atomically (core.render.save_figure at the
    pages' resolution)."""
    return _save_figure(fig, path, dpi=dpi)
