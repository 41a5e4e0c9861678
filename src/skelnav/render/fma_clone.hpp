#pragma once
// SKELNAV_FMA_CLONE before a hot function's definition compiles it twice, for the baseline
// x86-64 and for CPUs with FMA (and AVX), and lets the loader pick one (GCC target_clones,
// an ifunc). The ray caster's trilinear lerps and positions are multiply-adds: fused, a
// frame costs about 9% less (one thread, both benchmark scenes). Without FMA the same code
// runs unfused, so a frame may differ by float rounding between such machines; on one
// machine it is the same for any thread count.
// Functions inlined into a clone are compiled with it; other callees keep the baseline.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SKELNAV_FMA_CLONE __attribute__((target_clones("fma", "default")))
#else
#define SKELNAV_FMA_CLONE
#endif
