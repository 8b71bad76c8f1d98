"""Print the README's table of configuration keys from configs/default.toml (its comments are the source).

    python scripts/config_table.py
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
KEY = re.compile(r"^()(\w+)\s*=\s*(.*?)\s*(#\s*(.*))?$")  # key = value  # comment
DERIVED = re.compile(r"^(# )(\w+)\s*=\s*(\S+)\s+(#\s*(.*))$")  # # key = example  # comment: a derived default


def rows(text):
    section, key, value, comment = None, None, None, []
    for line in text.splitlines():
        m = re.match(r"^\[(\w+)\]", line)
        if m:
            if key:
                yield section, key, value, " ".join(comment)
            section, key = m.group(1), None
            continue
        # a key, or a key commented out, followed by its comment: its default derives from other keys (x_n = D + F)
        m = KEY.match(line) or DERIVED.match(line)
        if m and section:
            if key:
                yield section, key, value, " ".join(comment)
            key, value, comment = m.group(2), "derived" if m.group(1) else m.group(3), [m.group(5) or ""]
            continue
        m = re.match(r"^\s{8,}#\s*(.*)$", line)
        if m and key:
            comment.append(m.group(1).strip())
            continue
        if key and not line.strip().startswith("#") and not line.strip():
            yield section, key, value, " ".join(comment)
            key = None
    if key:
        yield section, key, value, " ".join(comment)


def main():
    print("| key | default | meaning [unit] (allowed) |")
    print("|---|---|---|")
    for section, key, value, comment in rows((ROOT / "configs/default.toml").read_text()):
        comment = comment.replace("|", "\\|").strip()
        print(f"| `{section}.{key}` | `{value}` | {comment} |")


if __name__ == "__main__":
    main()
