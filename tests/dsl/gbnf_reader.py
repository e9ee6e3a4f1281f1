"""A small reader of the GBNF subset ``export_grammar`` writes, for the tests.

It is independent of the exporter's code: it parses the text, recognises strings
with it (memoised sets of end positions; the exported grammars have no left
recursion) and derives random strings from it, so the round-trip tests check the
text a server would receive.
"""

from __future__ import annotations

import random
import re
from functools import cache

_TOKEN = re.compile(
    r'\s*(?:(?P<lit>"(?:[^"\\]|\\.)*")|(?P<cls>\[(?:[^\]\\]|\\.)*\])'
    r"(?P<plus>[+*])?|(?P<name>[A-Za-z0-9-]+)|(?P<bar>\|))"
)
_ESC = {"n": "\n", "t": "\t", "r": "\r", '"': '"', "\\": "\\"}


def _unescape(body: str) -> str:
    return re.sub(r"\\(.)", lambda m: _ESC[m.group(1)], body)


class Gbnf:
    """Rules ``{name: [alternative, ...]}``; an alternative is a list of items."""

    def __init__(self, text: str):
        self.rules: dict[str, list[list[tuple[str, str]]]] = {}
        for line in text.strip().splitlines():
            name, _, body = line.partition(" ::= ")
            alts: list[list[tuple[str, str]]] = [[]]
            pos = 0
            while pos < len(body):
                m = _TOKEN.match(body, pos)
                assert m and m.end() > pos, f"cannot read {body[pos:]!r}"
                pos = m.end()
                if m["bar"]:
                    alts.append([])
                elif m["lit"]:
                    alts[-1].append(("lit", _unescape(m["lit"][1:-1])))
                elif m["cls"]:
                    chars = _unescape(m["cls"][1:-1])
                    kind = {"+": "plus", "*": "star"}.get(m["plus"] or "", "cls")
                    alts[-1].append((kind, chars))
                else:
                    alts[-1].append(("ref", m["name"]))
            self.rules[name] = alts
        for alts in self.rules.values():
            for alt in alts:
                for kind, value in alt:
                    assert kind != "ref" or value in self.rules, value

    def accepts(self, text: str) -> bool:
        """Whether ``root`` derives exactly ``text``."""

        @cache
        def ends(name: str, start: int) -> frozenset[int]:
            out: set[int] = set()
            for alt in self.rules[name]:
                here = {start}
                for kind, value in alt:
                    nxt: set[int] = set()
                    for p in here:
                        if kind == "lit":
                            if text.startswith(value, p):
                                nxt.add(p + len(value))
                        elif kind == "ref":
                            nxt |= ends(value, p)
                        else:
                            q = p
                            if kind == "star":
                                nxt.add(p)
                            while q < len(text) and text[q] in value:
                                q += 1
                                nxt.add(q)
                                if kind == "cls":
                                    break
                    here = nxt
                out |= here
            return frozenset(out)

        return len(text) in ends("root", 0)

    def derive(self, rng: random.Random, max_steps: int = 400) -> str | None:
        """A random string of the language (None if it grew past ``max_steps`` rules)."""
        out: list[str] = []
        stack: list[tuple[str, str]] = [("ref", "root")]
        steps = 0
        while stack:
            kind, value = stack.pop()
            if kind == "lit":
                out.append(value)
            elif kind in ("cls", "plus", "star"):
                n = {"cls": 1, "plus": rng.randint(1, 3), "star": rng.randint(0, 2)}[
                    kind
                ]
                out.append("".join(rng.choice(value) for _ in range(n)))
            else:
                steps += 1
                if steps > max_steps:
                    return None
                alt = rng.choice(self.rules[value])
                stack.extend(reversed(alt))
        return "".join(out)
