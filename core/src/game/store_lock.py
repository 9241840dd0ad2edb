"""The lock of a run directory: one writer at a time, and no writer while someone reads.

A writer (``game run``, ``game analyze``...) holds an exclusive ``flock`` on ``DIR/run.lock``
for its lifetime (:meth:`RunLock.writer`), with its PID and command written in the file; a
second writer is refused in one line naming that PID and command. A writer waits up to
:data:`READER_WAIT_S` for readers that hold the shared lock, then is refused. Readers
(:meth:`RunLock.reader`) take a shared lock when ``run.lock`` exists and never create it, and
learn whether a writer is active (then the store may change under them).

``run.lock`` is never opened through a symbolic link (``O_NOFOLLOW``), so a planted link cannot
make a writer truncate another file; a lock path that is not a regular file is refused. Stores
of one process on one directory share one lock (counted), since ``flock`` locks belong to open
files: a second open of the file in the same process would otherwise block on itself. The lock
is released, and a writer's PID erased, when the last of them closes.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import stat
import time
from pathlib import Path

from .errors import StoreError

LOCKNAME = "run.lock"
#: how long a writer waits for read commands (``game show``...) that hold the shared lock
READER_WAIT_S = 10.0


class RunLock:
    """A ``flock`` on ``DIR/run.lock``, shared by every store of this process on that file
    (:attr:`held`, by the lock file's real path; :attr:`count` stores use it)."""

    held: dict[str, RunLock] = {}

    def __init__(self, key: str, fd: int, exclusive: bool):
        self.key, self.fd, self.exclusive, self.count = key, fd, exclusive, 1

    @classmethod
    def writer(cls, directory: Path, command: str) -> RunLock:
        """The exclusive lock of ``directory`` (waits a little for readers, then refuses)."""
        path = directory / LOCKNAME
        key = os.path.realpath(path)
        lock = cls.held.get(key)
        if lock is not None and lock.exclusive:  # this process writes it already
            lock.count += 1
            return lock
        if lock is None:
            try:  # never through a link: a planted run.lock must not truncate another file
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644)
            except OSError as exc:
                why = ("it is a symbolic link; remove it" if path.is_symlink()
                       else "the run directory must be writable")
                raise StoreError(f"cannot write {path}: {exc.strerror}; {why}") from None
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                os.close(fd)
                raise StoreError(f"{path} is not a regular file; remove it")
        else:
            fd = lock.fd
        deadline = time.monotonic() + READER_WAIT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                pass
            holder = cls._holder(path)
            if holder is not None:
                if lock is None:
                    os.close(fd)
                raise StoreError(f"{directory} is being written by process {holder}; wait for "
                                 "it or stop it")
            if time.monotonic() > deadline:
                if lock is None:
                    os.close(fd)
                raise StoreError(f"{directory} is being read by another process (game show, "
                                 "lineage, compare...); try again when it has finished")
            time.sleep(0.05)
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()} ({command})\n".encode(), 0)
        except OSError as exc:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
            raise StoreError(f"cannot write {path}: {exc.strerror}") from None
        if lock is None:
            lock = cls.held[key] = cls(key, fd, True)
        else:
            lock.exclusive, lock.count = True, lock.count + 1
        return lock

    @staticmethod
    def _holder(path: Path) -> str | None:
        """The writer holding ``path`` ("PID (command)"), or None when only readers hold it."""
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW)
        except OSError:
            return "another process"
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:  # an exclusive holder: a writer
                text = os.pread(fd, 200, 0).decode(errors="replace").strip()
                text = "".join(c if c.isprintable() else "?" for c in text)[:100]
                return text or "another process"
            fcntl.flock(fd, fcntl.LOCK_UN)
            return None
        finally:
            os.close(fd)

    @classmethod
    def reader(cls, directory: Path) -> tuple[RunLock | None, bool]:
        """A shared lock (never creating ``run.lock``) and whether a writer is active."""
        path = directory / LOCKNAME
        key = os.path.realpath(path)
        lock = cls.held.get(key)
        if lock is not None:
            lock.count += 1
            return lock, lock.exclusive
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:  # no lock file (or a link): no writer of this version opened it here
            return None, False
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None, True
        lock = cls.held[key] = cls(key, fd, False)
        return lock, False

    def release(self) -> None:
        """One store is done with the lock; the last one unlocks (a writer's file is emptied)."""
        self.count -= 1
        if self.count > 0:
            return
        del self.held[self.key]
        with contextlib.suppress(OSError):
            if self.exclusive:
                os.ftruncate(self.fd, 0)
            fcntl.flock(self.fd, fcntl.LOCK_UN)
        os.close(self.fd)
