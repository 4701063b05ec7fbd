"""Text from a URL, a box, an uploaded file or a worker message, made safe to show.

Panel's ``Str``, ``Markdown``, ``Alert`` and ``HTML`` panes all hand their text to the browser as HTML (checked in
Chromium with Panel 1.9: an ``<img onerror>`` in any of the four runs). Every such pane in the dashboard shows its
text through one of these, so a value is always shown as the characters it is, never as markup.
"""

from __future__ import annotations

import html
import re

# CommonMark lets any ASCII punctuation be backslash-escaped (shown as itself). '&', '<' and '>' are left to
# html.escape, whose entities (&amp; &lt; &gt;) Markdown shows as the characters; ';' belongs to those entities.
_MARKDOWN_PUNCTUATION = re.compile(r"""([!"#$%'()*+,\-./:=?@\[\\\]^_`{|}~])""")


def plain(text) -> str:
    """For a ``Str`` pane: the text shown as itself."""
    return html.escape(str(text), quote=False)


def plain_markdown(text) -> str:
    """For a ``Markdown`` or ``Alert`` pane: the text shown as itself (no markup, no link, no emphasis)."""
    return _MARKDOWN_PUNCTUATION.sub(r"\\\1", html.escape(str(text), quote=False))


def markdown_values(text) -> str:
    """For Markdown composed by the app around computed values (a summary, the modal line): its markup kept,
    any HTML in it shown as text."""
    return html.escape(str(text), quote=False)
