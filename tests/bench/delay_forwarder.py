#!/usr/bin/env python3
"""A TCP forwarder that delays each direction by a fixed time: the round trip
of an emulated link (bench/multires.sh puts it inside a network namespace whose
loopback carries the kernel's token bucket; netem, the usual delay qdisc, is
not available on the benchmark machines).

  delay_forwarder.py --listen PORT --to PORT --delay-ms MS [--ready FILE]

Listens on 127.0.0.1:PORT (0: any free port; the port is written to --ready,
then a newline), and for every connection opens one to 127.0.0.1:--to. Every
block read from one side is written to the other MS milliseconds after it was
read, in order. At most --queue-kib KiB wait in each direction: the reader
stops reading while that much is queued, so the sender sees the link's
backpressure rather than an unbounded buffer here. Runs until killed.
"""
import argparse
import asyncio
import collections
import os
import sys
import time


async def pipe(reader, writer, delay, queue_bytes):
    """Copies reader to writer, each block delayed by `delay` seconds."""
    queue = collections.deque()
    queued = 0
    more = asyncio.Event()   # something was queued, or the reader ended
    room = asyncio.Event()   # the queue fell below its bound
    room.set()
    ended = False

    async def read_side():
        nonlocal queued, ended
        while True:
            await room.wait()
            data = await reader.read(16384)
            if not data:
                break
            queue.append((time.monotonic() + delay, data))
            queued += len(data)
            if queued >= queue_bytes:
                room.clear()
            more.set()
        ended = True
        more.set()

    async def write_side():
        nonlocal queued
        while True:
            while not queue:
                if ended:
                    return
                more.clear()
                await more.wait()
            due, data = queue.popleft()
            wait = due - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            writer.write(data)
            await writer.drain()
            queued -= len(data)
            if queued < queue_bytes:
                room.set()

    try:
        await asyncio.gather(read_side(), write_side())
    except (ConnectionError, OSError):
        pass
    finally:
        try:
            writer.write_eof()
        except (OSError, RuntimeError):
            writer.close()


async def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--listen", type=int, required=True)
    p.add_argument("--to", type=int, required=True)
    p.add_argument("--delay-ms", type=float, required=True)
    p.add_argument("--queue-kib", type=int, default=256)
    p.add_argument("--ready")
    a = p.parse_args()
    if not (0 <= a.delay_ms <= 10000) or a.queue_kib < 16:
        sys.exit("delay_forwarder: --delay-ms must be in [0, 10000] and --queue-kib at least 16")
    delay, queue_bytes = a.delay_ms / 1000.0, a.queue_kib * 1024

    async def serve(client_reader, client_writer):
        try:
            server_reader, server_writer = await asyncio.open_connection("127.0.0.1", a.to)
        except OSError as e:
            print(f"delay_forwarder: cannot reach 127.0.0.1:{a.to}: {e}", file=sys.stderr)
            client_writer.close()
            return
        await asyncio.gather(pipe(client_reader, server_writer, delay, queue_bytes),
                             pipe(server_reader, client_writer, delay, queue_bytes))
        client_writer.close()
        server_writer.close()

    server = await asyncio.start_server(serve, "127.0.0.1", a.listen)
    port = server.sockets[0].getsockname()[1]
    if a.ready:
        with open(a.ready + ".tmp", "w") as f:
            f.write(f"{port}\n")
        os.replace(a.ready + ".tmp", a.ready)
    async with server:
        await server.serve_forever()


if __name__ == "__main__":
    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        pass
