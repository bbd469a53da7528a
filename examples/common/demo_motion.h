// SPDX-License-Identifier: MIT
/* examples/common — the scripted motion of the simulated demos, and the
 * attitude it must end in. The chip measures DEMO_SAMPLES samples of
 * DEMO_COUNTS counts at 16.4 LSB/(deg/s) (ICM-42688-P at +-2000 deg/s,
 * DS-000347 Table 1) and 1 kHz, then zero: (10, -20, 30) deg/s for 1 s.
 * From the identity that is one rotation by phi = (10, -20, 30) deg,
 * |phi| = 0.653042409 rad, q = (cos(|phi|/2), sin(|phi|/2) phi/|phi|),
 * computed in double precision (Python 3, math.cos/math.sin), not by sora:
 *   q = (0.9471638962094615, 0.08572403968437338,
 *        -0.17144807936874676, 0.2571721190531202)
 * and in Q2.30 words (round(q * 2^30)) for cores without an FPU. */
#ifndef SORA_EXAMPLES_DEMO_MOTION_H_
#define SORA_EXAMPLES_DEMO_MOTION_H_

#include <stdint.h>

#define DEMO_LSB_PER_DPS 16.4
#define DEMO_SAMPLES 1000u
#define DEMO_COUNTS_INIT \
  { 164, -328, 492 }

#define DEMO_Q_W 0.9471638962094615
#define DEMO_Q_X 0.08572403968437338
#define DEMO_Q_Y (-0.17144807936874676)
#define DEMO_Q_Z 0.2571721190531202

#define DEMO_Q30_INIT \
  { 1017009490, 92045487, -184090973, 276136460 }

/* Tolerance on the attitude error angle, rad: docs/accuracy.md's bounds
 * over 10^6 samples against an exact integration (float32 4.4e-5 rad,
 * fixed Q2.30 1.1e-6 rad); this run is 10^3 samples, so it must stay
 * within them. For Q2.30 words, a rotation error d moves each component by
 * at most d/2: 1.1e-6 / 2 * 2^30 = 591 LSB. */
#define DEMO_FLOAT_TOL_RAD 4.4e-5f
#define DEMO_Q30_TOL_LSB 591

/* Milliseconds the demo keeps polling after the motion, so the last
 * samples in the FIFO are read. */
#define DEMO_SETTLE_MS 20u

#endif /* SORA_EXAMPLES_DEMO_MOTION_H_ */
