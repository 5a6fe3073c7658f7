// Raises small thread-stack requests to 1 MiB for the whole process.
//
// Why: prometheus-cpp's exposer runs on civetweb, which Debian builds with a
// fixed 100 KiB worker stack (pthread_attr_setstacksize(102400)). glibc keeps
// a thread's static TLS on its stack, and LibTorch with its dependencies needs
// more static TLS than that, so every civetweb pthread_create fails with
// EINVAL ("Cannot create first worker thread") once LibTorch is loaded. This
// definition, exported from the executable (see server/CMakeLists.txt),
// interposes the libc function for every library in the process and forwards
// to it with at least 1 MiB. Thread-safe (the lookup is idempotent).
#include <dlfcn.h>
#include <pthread.h>

#include <cstddef>

extern "C" int pthread_attr_setstacksize(pthread_attr_t* attr, size_t size) {
  using Fn = int (*)(pthread_attr_t*, size_t);
  static Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "pthread_attr_setstacksize"));
  constexpr size_t kMinimum = size_t{1} << 20;
  return real(attr, size < kMinimum ? kMinimum : size);
}
