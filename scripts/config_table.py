"""Print the README's table of configuration keys from configs/default.toml (its comments are the source).

    python scripts/config_table.py
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rows(text):
    section, key, value, comment = None, None, None, []
    for line in text.splitlines():
        m = re.match(r"^\[(\w+)\]", line)
        if m:
            if key:
                yield section, key, value, " ".join(comment)
            section, key = m.group(1), None
            continue
        m = re.match(r"^(# )?(\w+)\s*=\s*(.*?)\s*(#\s*(.*))?$", line)
        if m and section:
            if key:
                yield section, key, value, " ".join(comment)
            # a key commented out has no default value: not set (derived from other keys, or not given), e.g.
            key, value = m.group(2), ("not set, e.g. " + m.group(3) if m.group(1) else m.group(3))
            comment = [m.group(5) or ""]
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
    for section, key, value, comment in rows((ROOT / "bevelsweep/configs/default.toml").read_text()):
        comment = comment.replace("|", "\\|").strip()
        shown = f"{value.split(', e.g. ')[0]}, e.g. `{value.split(', e.g. ')[1]}`" if value.startswith("not set") else f"`{value}`"
        print(f"| `{section}.{key}` | {shown} | {comment} |")


if __name__ == "__main__":
    main()
