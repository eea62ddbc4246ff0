#!/usr/bin/env python3
"""Measures a running `exmo serve` (docs/performance.md, "The server"): what idle connections
cost it, and how many small requests it answers per second.

  tools/serve_bench.py idle PID PORT COUNT   COUNT idle connections from 127.0.0.2, .3, ...
                                             (250 each), then the server's threads and resident
                                             memory (/proc/PID/status) and the time of one
                                             GET /api/machines from 127.0.0.1 meanwhile
  tools/serve_bench.py rate PORT CLIENTS SECONDS [PATH]
                                             POST /api/fk (or GET PATH) over CLIENTS kept-alive
                                             connections (one process each) for SECONDS:
                                             requests per second

Loopback only; the connections are closed when it exits.
"""
import http.client
import json
import multiprocessing
import resource
import socket
import sys
import time

FK = json.dumps({"cylinders": [1.2, 1.2, 1.2]})


def status(pid):
    fields = {}
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            fields[key] = value.strip()
    return fields


def one_get(port):
    start = time.perf_counter()
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    c.request("GET", "/api/machines", headers={"Host": f"127.0.0.1:{port}"})
    answer = c.getresponse()
    answer.read()
    c.close()
    return answer.status, time.perf_counter() - start


def idle(pid, port, count):
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, count + 256), hard))
    before = status(pid)
    held = []
    for k in range(count):
        s = socket.socket()
        s.bind((f"127.0.0.{2 + k // 250}", 0))
        s.connect(("127.0.0.1", port))
        held.append(s)
    time.sleep(1.0)
    after = status(pid)
    code, seconds = one_get(port)
    print(f"{count} idle connections: server threads {before['Threads']} -> {after['Threads']}, "
          f"resident {before['VmRSS']} -> {after['VmRSS']}; "
          f"GET /api/machines from 127.0.0.1 meanwhile: {code} in {seconds * 1e3:.1f} ms")


def client(port, seconds, path, counts):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    c.connect()
    c.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    headers = {"Host": f"127.0.0.1:{port}", "Content-Type": "application/json"}
    done = 0
    until = time.perf_counter() + seconds
    while time.perf_counter() < until:
        if path == "/api/fk":
            c.request("POST", path, body=FK, headers=headers)
        else:
            c.request("GET", path, headers=headers)
        answer = c.getresponse()
        answer.read()
        if answer.status != 200:
            raise SystemExit(f"status {answer.status}")
        done += 1
    counts.put(done)


def rate(port, clients, seconds, path):
    counts = multiprocessing.Queue()
    workers = [multiprocessing.Process(target=client, args=(port, seconds, path, counts))
               for _ in range(clients)]
    for w in workers:
        w.start()
    total = sum(counts.get() for _ in workers)
    for w in workers:
        w.join()
    print(f"{'POST' if path == '/api/fk' else 'GET'} {path} over {clients} kept-alive connection(s) for {seconds:g} s: "
          f"{total / seconds:.0f} requests per second")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "idle":
        idle(int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]))
    elif len(sys.argv) in (5, 6) and sys.argv[1] == "rate":
        rate(int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]),
             sys.argv[5] if len(sys.argv) == 6 else "/api/fk")
    else:
        raise SystemExit(__doc__)
