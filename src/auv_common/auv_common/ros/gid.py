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

"""
Raw subscriptions that say which publisher sent each message (its GID), for rclpy 7.1.

rclpy's ``take_message`` reads ``rmw_message_info_t`` but returns only its timestamps and
sequence numbers: the publisher's GID (``publisher_gid``) is dropped, and rclpy 7.1 has no
other way to get it.  :class:`GidSubscription` takes each message with
``rcl_take_serialized_message`` of the very ``librcl.so`` rclpy loaded (through ctypes) and
hands the callback the CDR bytes and the 16-byte GID, which equals the ``endpoint_gid`` that
``Node.get_publishers_info_by_topic`` reports for the publisher (so the GID names the node).

It is a :class:`rclpy.waitable.Waitable` that owns an ``_rclpy.Subscription``: the Python
executors and the C++ ``EventsExecutor`` (whose own subscription path takes in C++ and
would bypass any Python override) both serve it.  Its ``execute`` is a plain function (the
``EventsExecutor`` then calls it directly instead of running an asyncio loop per message)
whose return value the Python executors can ``await``.

Layouts (checked against the Jazzy headers: rmw 7.3 ``rmw/types.h``, rcutils
``uint8_array.h``, rcl 9.2 ``rcl/subscription.h``) are verified at the first message:
``publisher_gid.implementation_identifier`` must be the rmw implementation's name, else
:class:`GidLayoutError` (a different rmw/rcl ABI) instead of garbage GIDs.
"""

from __future__ import annotations

import ctypes
from ctypes import (byref, c_bool, c_char_p, c_int, c_int64, c_size_t, c_uint64, c_uint8,
                    c_void_p, POINTER, Structure)
import os
import sys
from typing import Callable

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.qos import QoSProfile
from rclpy.type_support import check_is_valid_msg_type
from rclpy.waitable import NumberOfEntities, Waitable

__all__ = ['GidSubscription', 'GidLayoutError', 'gid_hex', 'endpoint_gid']

GID_SIZE = 16                           # RMW_GID_STORAGE_SIZE (Jazzy)
_RCL_RET_OK = 0
_RCL_RET_SUBSCRIPTION_TAKE_FAILED = 401


class GidLayoutError(RuntimeError):
    """The rmw message info does not have the layout this module was written for."""


def _loaded_lib(name: str) -> str:
    """Path of an already loaded shared library (rclpy's own copy), else the venv's."""
    try:
        with open('/proc/self/maps', encoding='utf-8') as fh:
            for line in fh:
                path = line.rsplit(None, 1)[-1]
                if os.path.basename(path) == name:
                    return path
    except OSError:
        pass
    return os.path.join(sys.prefix, 'lib', name)


class _Allocator(Structure):            # rcutils_allocator_t
    _fields_ = [('allocate', c_void_p), ('deallocate', c_void_p), ('reallocate', c_void_p),
                ('zero_allocate', c_void_p), ('state', c_void_p)]


class _U8Array(Structure):              # rcutils_uint8_array_t == rcl_serialized_message_t
    _fields_ = [('buffer', c_void_p), ('buffer_length', c_size_t),
                ('buffer_capacity', c_size_t), ('allocator', _Allocator)]


class _Gid(Structure):                  # rmw_gid_t
    _fields_ = [('implementation_identifier', c_char_p), ('data', c_uint8 * GID_SIZE)]


class _MsgInfo(Structure):              # rmw_message_info_t
    _fields_ = [('source_timestamp', c_int64), ('received_timestamp', c_int64),
                ('publication_sequence_number', c_uint64),
                ('reception_sequence_number', c_uint64),
                ('publisher_gid', _Gid), ('from_intra_process', c_bool)]


_LIBS: list = []


def _libs():
    """(rcl_take_serialized_message, rcutils_uint8_array_init, ..._fini), bound once."""
    if not _LIBS:
        rcl = ctypes.CDLL(_loaded_lib('librcl.so'))
        rcutils = ctypes.CDLL(_loaded_lib('librcutils.so'))
        take = rcl.rcl_take_serialized_message
        take.restype = c_int            # argtypes left unset: byref()s are passed (faster)
        init = rcutils.rcutils_uint8_array_init
        init.argtypes = [POINTER(_U8Array), c_size_t, POINTER(_Allocator)]
        init.restype = c_int
        fini = rcutils.rcutils_uint8_array_fini
        fini.argtypes = [POINTER(_U8Array)]
        fini.restype = c_int
        default = rcutils.rcutils_get_default_allocator
        default.restype = _Allocator
        _LIBS.extend((take, init, fini, default))
    return _LIBS


def gid_hex(gid: bytes) -> str:
    """Format a GID as dotted hex (``01.0f.a3...``), as ``ros2 topic info -v`` prints it."""
    return '.'.join(f'{b:02x}' for b in gid)


def endpoint_gid(info) -> bytes:
    """``TopicEndpointInfo.endpoint_gid`` as the bytes :class:`GidSubscription` reports."""
    return bytes(info.endpoint_gid)[:GID_SIZE]


class _Done:
    """
    The result of ``execute``: the callback has already run.

    The Python executors ``await`` it (done at once); the ``EventsExecutor`` of rclpy 7.1
    wraps it in a ``Task`` and calls it (a no-op).
    """

    __slots__ = ()

    def __await__(self):
        return iter(())

    def __call__(self) -> None:
        return None


_DONE = _Done()


class GidSubscription(Waitable):
    """
    A raw subscription whose ``callback(data: bytes, gid: bytes)`` gets the publisher GID.

    ``topic_name``, ``get_publisher_count()`` and ``destroy()`` as on a rclpy Subscription.
    """

    def __init__(self, node, msg_type, topic: str, callback: Callable[[bytes, bytes], None],
                 qos_profile, callback_group=None):
        super().__init__(callback_group or node.default_callback_group)
        if isinstance(qos_profile, int):
            qos_profile = QoSProfile(depth=qos_profile)
        check_is_valid_msg_type(msg_type)
        self._take, init, self._fini, default = _libs()
        with node.handle:
            self._impl = _rclpy.Subscription(node.handle, msg_type, topic,
                                             qos_profile.get_c_qos_profile())
        self.node, self.msg_type, self.callback = node, msg_type, callback
        self.qos_profile = qos_profile
        self._buf = _U8Array()
        alloc = default()
        if init(byref(self._buf), 1024, byref(alloc)) != 0:
            raise MemoryError('rcutils_uint8_array_init failed')
        self._info = _MsgInfo()
        self._ptr = c_void_p(self._impl.pointer)
        self._buf_ref, self._info_ref = byref(self._buf), byref(self._info)
        self._gid_addr = (ctypes.addressof(self._info) + _MsgInfo.publisher_gid.offset
                          + _Gid.data.offset)
        self._checked = False
        self._idx = None
        self._ready = False
        self._destroyed = False
        node.add_waitable(self)

    # ---- the rclpy Subscription surface the graph uses -----------------------------------
    @property
    def topic_name(self) -> str:
        with self._impl:
            return self._impl.get_topic_name()

    def get_publisher_count(self) -> int:
        with self._impl:
            return self._impl.get_publisher_count()

    # ---- taking --------------------------------------------------------------------------
    def _check_layout(self) -> None:
        from rclpy.utilities import get_rmw_implementation_identifier
        want = get_rmw_implementation_identifier().encode()
        got = self._info.publisher_gid.implementation_identifier
        if got != want:
            raise GidLayoutError(f'rmw_message_info_t.publisher_gid.implementation_identifier '
                                 f'is {got!r}, expected {want!r}: this rmw/rcl does not have '
                                 f'the Jazzy layout auv_common.ros.gid was written for')
        self._checked = True

    def take(self) -> tuple[bytes, bytes] | None:
        """One message: ``(CDR bytes, publisher GID)``, or None when nothing is queued."""
        with self._impl:                # raises InvalidHandle once destroyed
            ret = self._take(self._ptr, self._buf_ref, self._info_ref, None)
        if ret != _RCL_RET_OK:
            if ret == _RCL_RET_SUBSCRIPTION_TAKE_FAILED:
                return None
            raise RuntimeError(f'{self._impl.get_topic_name()}: rcl_take_serialized_message '
                               f'failed ({ret})')
        if not self._checked:
            self._check_layout()
        buf = self._buf
        return (ctypes.string_at(buf.buffer, buf.buffer_length),
                ctypes.string_at(self._gid_addr, GID_SIZE))

    # ---- Waitable ------------------------------------------------------------------------
    def __enter__(self):
        self._impl.__enter__()

    def __exit__(self, t, v, tb):
        self._impl.__exit__(t, v, tb)

    def get_num_entities(self) -> NumberOfEntities:
        return NumberOfEntities(num_subs=1)

    def add_to_wait_set(self, wait_set) -> None:
        with self._impl:
            self._idx = wait_set.add_subscription(self._impl)

    def is_ready(self, wait_set) -> bool:
        if self._idx is not None and wait_set.is_ready('subscription', self._idx):
            self._ready = True
        return self._ready

    def take_data(self):
        if not self._ready:
            return None
        self._ready = False
        return self.take()

    def execute(self, taken):           # noqa: D102 - plain function, see the module doc
        if taken is not None:
            self.callback(taken[0], taken[1])
        return _DONE

    def destroy(self) -> None:
        if self._destroyed:
            return
        self._destroyed = True
        try:
            self.node.remove_waitable(self)
        except Exception:               # noqa: BLE001 - node already destroyed
            pass
        self._impl.destroy_when_not_in_use()
        self._fini(byref(self._buf))
