/* The paper's systems, for the test suites. */
#ifndef SPT_TEST_PAPER_MODELS_H
#define SPT_TEST_PAPER_MODELS_H

#include <check.h>

#include "spintol.h"

/* A shaft spinning about z at Omega (joint "spin"), then nbars uniform bars (parameter
 * m = 3 kg; L = 1 m for one bar, L1, L2, ... for more) hinged about y (bodies bar1, bar2, ..., joints
 * theta1, theta2, ...; one bar: bar, theta), each at the tip of the previous one.  Finalized; asserts on failure. */
spt_model *paper_pendulum(int nbars);

#endif
