// Names the calling thread (at most 15 characters are kept): a thread profile
// (core/runtime/thread_profile.hpp, `doblab run --profile`) and `top -H` then tell doblab's own
// threads apart; a thread left with the process's name is one of the middleware's or a library's.
#pragma once

#include <pthread.h>

namespace doblab {

inline void name_this_thread(const char* name) { pthread_setname_np(pthread_self(), name); }

}  // namespace doblab
