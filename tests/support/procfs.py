"""What a process uses, read from Linux's /proc: resident memory and threads."""

from __future__ import annotations

__all__ = ["rss_bytes", "thread_count"]


def rss_bytes(pid: int | str = "self") -> int:
    """Resident memory of a process (this one by default) [bytes] (Linux)."""
    return _proc_status(pid, "VmRSS") * 1024


def thread_count(pid: int | str = "self") -> int:
    """Threads of a process (this one by default) (Linux)."""
    return _proc_status(pid, "Threads")


def _proc_status(pid: int | str, field: str) -> int:
    with open(f"/proc/{pid}/status", encoding="ascii") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise KeyError(field)
