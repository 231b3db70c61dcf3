"""The internal style sheets vector editors write (Illustrator's default ``.cls-1{fill:#f00}``).

Only what such files use is read: rules whose selectors are a class (``.cls-1``), an id
(``#Face``) or an element name (``path``), comma-separated; anything else (descendant or
pseudo selectors, ``@media``) is skipped and named in a warning. An element's paint is then,
weakest first: presentation attributes, element-name rules, class rules, id rules, its
``style`` attribute (CSS's cascade for these cases).
"""

from __future__ import annotations

import re

_RULE = re.compile(r"([^{}]+)\{([^{}]*)\}")
_SIMPLE = re.compile(r"[.#]?[A-Za-z_][\w-]*")


def read_rules(root) -> tuple[dict[str, dict[str, str]], list[str]]:
    """Declarations by selector from every ``<style>`` element, and what could not be read."""
    rules: dict[str, dict[str, str]] = {}
    skipped: list[str] = []
    for element in root.iter("{http://www.w3.org/2000/svg}style"):
        text = re.sub(r"/\*.*?\*/", "", "".join(element.itertext()), flags=re.DOTALL)
        for selectors, body in _RULE.findall(text):
            declarations = declarations_of(body)
            for selector in (s.strip() for s in selectors.split(",")):
                if _SIMPLE.fullmatch(selector):
                    rules.setdefault(selector, {}).update(declarations)
                elif selector:
                    skipped.append(selector[:40])
    warnings = [f"style-sheet selectors toonvec does not read: {', '.join(dict.fromkeys(skipped))}"] if skipped else []
    return rules, warnings


def declarations_of(text: str) -> dict[str, str]:
    """``name: value`` pairs of a declaration block or ``style`` attribute (``!important`` dropped)."""
    out = {}
    for declaration in text.split(";"):
        name, _, value = declaration.partition(":")
        if value.strip():
            out[name.strip().lower()] = value.replace("!important", "").strip()
    return out


def cascade(element, tag: str, rules: dict[str, dict[str, str]]) -> dict[str, str]:
    """The element's own declarations after the style sheets and its ``style`` attribute."""
    props = {k: v for k, v in element.attrib.items() if isinstance(k, str) and "{" not in k}
    for selector in (tag, *(f".{c}" for c in (element.get("class") or "").split()), f"#{element.get('id')}"):
        props.update(rules.get(selector, {}))
    props.update(declarations_of(element.get("style") or ""))
    return props
