"""Python values -> the config registry's "KEY=VALUE" override strings, as `--set` takes them; the C++ side checks
every key and value (with "did you mean"), so nothing is validated here."""


def override_strings(values, prefix=""):
    """{key: value} -> ["<prefix>key=value", ...]: bools as true/false, lists as [a, b]."""
    out = []
    for key, value in (values or {}).items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, (list, tuple)):
            value = "[" + ", ".join(str(v) for v in value) + "]"
        out.append(f"{prefix}{key}={value}")
    return out
