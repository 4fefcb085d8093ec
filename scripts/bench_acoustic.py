#!/usr/bin/env python3
# Copyright 2026 AUV formation team
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Speed of auv_common.core.acoustic: microseconds per packet to encode and to decode.

    source scripts/env.sh && python scripts/bench_acoustic.py [--repeat 5]

Packets with a full target estimate (heading, speed, covariance), alone and in deliveries
of 3 and 30 packets; for comparison the same with rclpy (serialize_message of a generated
message built field by field, deserialize_message into the class) when rclpy and the built
auv_interfaces are importable.  Best of ``--repeat`` runs; a benchmark, not a test.
"""

import argparse
import math
import sys
import timeit
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
try:
    from auv_common.core import acoustic as A
except ImportError:           # not built / env.sh not sourced: the source tree will do
    sys.path.insert(0, str(_ROOT / 'src' / 'auv_common'))
    from auv_common.core import acoustic as A


def packet(i: int) -> A.Packet:
    target = A.TargetFields(12_300_000_000 + i, 110.0 + i, 240.0, 1.2, 1.5,
                            tuple(0.01 * k for k in range(16)))
    return A.Packet(9_900_000_000, i, A.MODE_TRACK, 0, i, (-10.0 * i, 5.0 * i),
                    (1.5, 0.01, -0.002, 100.0 + i, 200.0 - i, math.radians(60)), target)


def best_us(fn, number: int, repeat: int, per: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number / per * 1e6


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--repeat', type=int, default=5)
    args = ap.parse_args()
    rows = []
    p = packet(1)
    data = A.encode_packet(p)
    rows.append(('AcousticPacket', 1, len(data),
                 best_us(lambda: A.encode_packet(p), 20000, args.repeat, 1),
                 best_us(lambda: A.decode_packet(data), 20000, args.repeat, 1)))
    for n in (3, 30):
        ps = [packet(i) for i in range(n)]
        d = A.encode_delivery(10_000_000_000, 0, ps)
        number = 40000 // n
        rows.append((f'AcousticDelivery[{n}]', n, len(d),
                     best_us(lambda: A.encode_delivery(10_000_000_000, 0, ps), number,
                             args.repeat, n),
                     best_us(lambda: A.decode_delivery(d), number, args.repeat, n)))
    rclpy_rows = []
    try:
        from rclpy.serialization import deserialize_message, serialize_message
        from auv_interfaces.msg import AcousticDelivery
        sys.path.insert(0, str(_ROOT / 'src' / 'auv_common' / 'test'))
        from acoustic_samples import delivery_msg
        for n in (1, 3, 30):
            dd = A.Delivery(10_000_000_000, 0, tuple(packet(i) for i in range(n)))
            msg = delivery_msg(dd)
            raw = serialize_message(msg)
            number = 4000 // n
            rclpy_rows.append((
                f'rclpy AcousticDelivery[{n}]',
                best_us(lambda: serialize_message(delivery_msg(dd)), number, args.repeat, n),
                best_us(lambda: serialize_message(msg), number, args.repeat, n),
                best_us(lambda: deserialize_message(raw, AcousticDelivery), number,
                        args.repeat, n)))
    except ImportError as exc:
        print(f'(no rclpy comparison: {exc})')
    print(f'Python {sys.version.split()[0]}; microseconds per packet, best of {args.repeat}')
    print(f'{"auv_common.core.acoustic":28s} {"bytes":>6s} {"encode":>8s} {"decode":>8s}')
    for name, _, size, enc, dec in rows:
        print(f'{name:28s} {size:6d} {enc:8.2f} {dec:8.2f}')
    if rclpy_rows:
        print(f'{"rclpy (generated class)":28s} {"build+ser":>10s} {"serialize":>10s} '
              f'{"deserialize":>12s}')
        for name, build_ser, ser, deser in rclpy_rows:
            print(f'{name:28s} {build_ser:10.2f} {ser:10.2f} {deser:12.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
