"""A file system whose files never finish reading: what a stalled network mount
looks like to a program (tests/test_stalled_reads.py). A minimal FUSE server
over /dev/fuse in pure Python, mounted with mount(2), so it needs root (or
CAP_SYS_ADMIN) and /dev/fuse; nothing is installed for it.

    python tests/stall_fs.py MOUNTPOINT NAME [NAME ...]

Each NAME is a regular file of 4096 bytes in MOUNTPOINT: stat and lookups
answer at once; once a file is opened the server answers nothing more, so its
read waits forever (killably: a process that exits is not held by it). One
mount serves one reader. The server
prints "ready" once mounted; killing it aborts the connection (pending reads
fail with ENOTCONN) and the caller unmounts with `umount -l`.
"""

from __future__ import annotations

import ctypes
import errno
import os
import stat
import struct
import sys
import threading
import time

# Opcodes of the FUSE protocol (linux/fuse.h).
LOOKUP, FORGET, GETATTR, OPEN, READ, RELEASE, FLUSH, INIT = 1, 2, 3, 14, 15, 18, 25, 26
OPENDIR, RELEASEDIR, INTERRUPT, BATCH_FORGET = 27, 29, 36, 42
NO_REPLY = {FORGET, INTERRUPT, BATCH_FORGET}
IN_HEADER = struct.Struct("<IIQQIIII")  # len, opcode, unique, nodeid, uid, gid, pid, padding
OUT_HEADER = struct.Struct("<IiQ")  # len, error, unique
ROOT, SIZE = 1, 4096
FOPEN_DIRECT_IO = 1
WARMUP = ".warmup"


def attr(ino: int, mode: int, size: int) -> bytes:
    """struct fuse_attr (88 bytes)."""
    return struct.pack("<QQQQQQIIIIIIIIII", ino, size, (size + 511) // 512, 0, 0, 0, 0, 0, 0, mode, 1, 0, 0, 0, 4096, 0)


def main(mountpoint: str, names: list[str]) -> None:
    fd = os.open("/dev/fuse", os.O_RDWR)
    libc = ctypes.CDLL(None, use_errno=True)
    options = f"fd={fd},rootmode=40000,user_id=0,group_id=0,allow_other".encode()
    if libc.mount(b"stallfs", mountpoint.encode(), b"fuse", 0, options) != 0:
        e = ctypes.get_errno()
        sys.exit(f"mount: {os.strerror(e)}")
    inodes = {name.encode(): ROOT + 1 + i for i, name in enumerate(names)}
    # A file the server opens and closes itself first: its FLUSH is answered with
    # ENOSYS, after which the kernel sends no FLUSH on close (a reader that exits
    # would otherwise wait for the answer to one).
    warmup = len(names) + 2
    inodes[WARMUP.encode()] = warmup
    threading.Thread(target=lambda: os.close(os.open(os.path.join(mountpoint, WARMUP), os.O_RDONLY))).start()
    ready = False

    def reply(unique: int, body: bytes = b"", error: int = 0) -> None:
        os.write(fd, OUT_HEADER.pack(OUT_HEADER.size + len(body), -error, unique) + body)

    while True:
        try:
            req = os.read(fd, 1 << 17)
        except OSError as e:
            if e.errno in (errno.ENODEV, errno.EBADF):  # unmounted
                return
            if e.errno == errno.EINTR:
                continue
            raise
        _, opcode, unique, node, *_ = IN_HEADER.unpack_from(req)
        arg = req[IN_HEADER.size :]
        if opcode in NO_REPLY or opcode == READ:
            continue
        if opcode == INIT:
            _major, minor, readahead, _flags = struct.unpack_from("<IIII", arg)
            # struct fuse_init_out up to flags2 (the kernel takes a reply shorter than its own).
            reply(unique, struct.pack("<IIIIHHIIHHII", 7, min(minor, 31), readahead, 0, 16, 12, 4096, 1, 1, 0, 0, 0))
        elif opcode == GETATTR:
            body = attr(ROOT, stat.S_IFDIR | 0o755, 0) if node == ROOT else attr(node, stat.S_IFREG | 0o644, SIZE)
            reply(unique, struct.pack("<QII", 3600, 0, 0) + body)
        elif opcode == LOOKUP:
            ino = inodes.get(arg.rstrip(b"\0"))
            if node != ROOT or ino is None:
                reply(unique, error=errno.ENOENT)
            else:
                reply(unique, struct.pack("<QQQQII", ino, 0, 3600, 3600, 0, 0) + attr(ino, stat.S_IFREG | 0o644, SIZE))
        elif opcode == OPEN and node == warmup:
            reply(unique, struct.pack("<QII", 0, FOPEN_DIRECT_IO, 0))
        elif opcode == FLUSH:
            reply(unique, error=errno.ENOSYS)
            if not ready:
                ready = True
                print("ready", flush=True)
        elif opcode == OPEN:
            # FOPEN_DIRECT_IO: reads skip the page cache. Then the server stops reading
            # requests: the read stays queued in the kernel, where its reader waits
            # killably, as on a stalled network mount (a process that exits is not
            # held by it; a request the server had taken would hold it until answered).
            reply(unique, struct.pack("<QII", 0, FOPEN_DIRECT_IO, 0))
            while True:
                time.sleep(3600)
        elif opcode == OPENDIR:
            reply(unique, struct.pack("<QII", 0, 0, 0))
        elif opcode in (RELEASE, RELEASEDIR):
            reply(unique)
        else:
            reply(unique, error=errno.ENOSYS)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
