// SPDX-License-Identifier: LGPL-2.1-or-later
// The one way the elements take a lock: scoped guards for a GMutex and for a
// GstObject's object lock, so that no early return can leave a lock held.
// GLib's g_autoptr(GMutexLocker) covers GMutex only and is a C macro; these
// give both locks the same C++ shape, movable into a narrower scope.
#pragma once

#include <gst/gst.h>

namespace miketalk {

// Holds `mutex` from construction to destruction (or unlock()).
class MutexGuard {
 public:
  explicit MutexGuard(GMutex* mutex) : mutex_(mutex) { g_mutex_lock(mutex_); }
  ~MutexGuard() { unlock(); }
  MutexGuard(const MutexGuard&) = delete;
  MutexGuard& operator=(const MutexGuard&) = delete;

  // Releases early; the destructor then does nothing.
  void unlock() {
    if (mutex_ != nullptr) g_mutex_unlock(mutex_);
    mutex_ = nullptr;
  }

 private:
  GMutex* mutex_;
};

// Holds GST_OBJECT_LOCK(object) from construction to destruction (or unlock()).
class ObjectLockGuard {
 public:
  explicit ObjectLockGuard(gpointer object) : object_(GST_OBJECT(object)) { GST_OBJECT_LOCK(object_); }
  ~ObjectLockGuard() { unlock(); }
  ObjectLockGuard(const ObjectLockGuard&) = delete;
  ObjectLockGuard& operator=(const ObjectLockGuard&) = delete;

  void unlock() {
    if (object_ != nullptr) GST_OBJECT_UNLOCK(object_);
    object_ = nullptr;
  }

 private:
  GstObject* object_;
};

}  // namespace miketalk
