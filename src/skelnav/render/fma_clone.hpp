#pragma once
// SKELNAV_FMA_CLONE before a hot function's definition compiles it three times, for the
// baseline x86-64, for CPUs with FMA (and AVX), and for x86-64-v4 (AVX-512), and lets the
// loader pick one (GCC target_clones, an ifunc). The ray caster's trilinear lerps and positions
// are multiply-adds: fused, a frame costs about 9% less (one thread, both benchmark scenes).
// The x86-64-v4 clone computes the same as the FMA one (the same fused operations), but its 32
// vector registers hold more of the position loop's state (fewer of cast_many's instructions
// touch the stack), and a frame costs 2-3% less (one thread, both benchmark scenes, the same
// frames: bench/render/compare_builds.sh). Without FMA the same code runs unfused, so a frame may differ by float
// rounding between such machines; on one machine it is the same for any thread count.
// Functions inlined into a clone are compiled with it; other callees keep the baseline.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SKELNAV_FMA_CLONE __attribute__((target_clones("arch=x86-64-v4", "fma", "default")))
#else
#define SKELNAV_FMA_CLONE
#endif
