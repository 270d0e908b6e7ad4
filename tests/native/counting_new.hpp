// The allocation counter of the no-allocation checks (no_malloc.cpp, no_malloc_tick.cpp): every
// operator new while g_counting is set adds one to g_allocations. Included by one translation
// unit per test program (it defines the global operator new and delete).
#pragma once

#include <cstdlib>
#include <new>

static bool g_counting = false;
static long g_allocations = 0;

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
