#!/usr/bin/env python3
"""Generates tests/text/data/clip_pretokenize_cases.json: random strings made of the characters
that stress CLIP's text cleaning and pre-tokenising regex (exotic whitespace, HTML entities,
apostrophes and contractions, Greek sigma, dotted I, long s, combining marks, emoji, CJK, digits
in other scripts, the special-token strings), with what CPython's html.unescape / str.strip /
str.lower and the `regex` module make of them, exactly as simple_tokenizer.py computes it (minus
ftfy). The C++ tokenizer test replays every case.

Run from the repository root:  python3 tools/text/generate_pretokenize_cases.py
"""
import html
import json
import random
import sys

import regex

OUT = "tests/text/data/clip_pretokenize_cases.json"
PATTERN = regex.compile(
    r"""<\|startoftext\|>|<\|endoftext\|>|'s|'t|'re|'ve|'m|'ll|'d|[\p{L}]+|[\p{N}]|[^\s\p{L}\p{N}]+""",
    regex.IGNORECASE)

PIECES = [
    "a", "walk", "Person", "JUMPS", "x", "e", "s", "t", "re", "ll", "d", "m", "ve",
    "'", "'", "''", "'s", "'S", "'t", "'re", "'ll", "'d", "'m", "'ve", "n't",
    "0", "7", "42", "3.5", "\u0663", "\u00b2", "\u00bd", "\u2167",
    " ", " ", "  ", "\t", "\n", "\r\n", "\u00a0", "\u2003", "\u3000", "\u0085", "\u001c", "\u001f",
    "\u200b", "\u2028",
    ".", ",", "!", "?", "...", "--", "(", ")", ";", ":", "-", "/", "_", "#", "<", ">", "|", "&",
    "&amp;", "&amp;amp;", "&lt;", "&gt;", "&quot;", "&#39;", "&#x27;", "&#65;", "&#x263a;",
    "&copy", "&copy;", "&notin;", "&noti", "&ampx", "&#150;", "&#0;", "&#xd800;", "&bogus;",
    "\u03a3", "\u03a3\u0391", "\u0391\u03a3", "\u03c3", "\u0130", "\u017f", "\u212a", "\u00df",
    "\u1e9e", "caf\u00e9", "e\u0301", "\u0301", "\u00c9", "\u00dc", "\u0149",
    "\U0001f44b", "\U0001f600", "\u2764\ufe0f", "\u8d70\u308b\u4eba", "\u4eba", "\u0436\u0416",
    "\u01c5", "\u1f88", "\u2160",
    "<|startoftext|>", "<|endoftext|>", "<|ENDOFTEXT|>", "<|\u017ftartoftext|>", "<|endoftext",
]


def clean(text):
    text = html.unescape(html.unescape(text)).strip()
    text = regex.sub(r"\s+", " ", text).strip()
    return text.lower()


def main():
    rng = random.Random(20260314)
    cases = []
    for _ in range(400):
        n = rng.randint(1, 14)
        text = "".join(rng.choice(PIECES) for _ in range(n))
        cleaned = clean(text)
        cases.append({"text": text, "cleaned": cleaned, "pieces": PATTERN.findall(cleaned)})
    doc = {
        "generator": "tools/text/generate_pretokenize_cases.py",
        "python": sys.version.split()[0],
        "regex": regex.__version__,
        "cases": cases,
    }
    with open(OUT, "w", encoding="utf-8") as f:
        json.dump(doc, f, ensure_ascii=True, indent=0)
        f.write("\n")
    print(f"wrote {OUT}: {len(cases)} cases")


if __name__ == "__main__":
    main()
