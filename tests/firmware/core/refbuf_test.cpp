// The reference buffer: order, capacity, overflow / gap / underrun counters.
#include <gtest/gtest.h>

#include "bench_fixture.hpp"

extern "C" {
#include "core/refbuf.h"
}

using RefBuf = BenchTest;

static reference_knot_t knot(float t) {
  reference_knot_t k = {};
  k.t_s = t;
  k.q_d[0] = t * 2.0f;
  return k;
}

TEST_F(RefBuf, FifoOrderAndFullCapacity) {
  refbuf_init();
  EXPECT_EQ(refbuf_free(), REFBUF_CAPACITY);
  for (unsigned i = 0; i < REFBUF_CAPACITY; ++i) {
    reference_knot_t k = knot((float)i);
    ASSERT_TRUE(refbuf_push(&k));
  }
  EXPECT_EQ(refbuf_free(), 0u);
  reference_knot_t extra = knot(100.0f);
  EXPECT_FALSE(refbuf_push(&extra));
  reference_knot_t k, next;
  ASSERT_TRUE(refbuf_peek_next(&next));
  EXPECT_EQ(next.t_s, 1.0f);
  for (unsigned i = 0; i < REFBUF_CAPACITY; ++i) {
    ASSERT_TRUE(refbuf_pop(&k));
    EXPECT_EQ(k.t_s, (float)i);
    EXPECT_EQ(k.q_d[0], 2.0f * (float)i);
  }
  EXPECT_FALSE(refbuf_pop(&k));
  refbuf_stats_t st;
  refbuf_stats(&st);
  EXPECT_EQ(st.overflows, 1u);
  EXPECT_EQ(st.pushed, REFBUF_CAPACITY);
  EXPECT_EQ(st.popped, REFBUF_CAPACITY);
}

TEST_F(RefBuf, WrapsAroundManyTimes) {
  refbuf_init();
  reference_knot_t k;
  for (int i = 0; i < 1000; ++i) {
    reference_knot_t in = knot((float)i);
    ASSERT_TRUE(refbuf_push(&in));
    if (i % 3 == 0) {
      in = knot((float)i + 0.5f);
      ASSERT_TRUE(refbuf_push(&in));
    }
    while (refbuf_count() > 4) ASSERT_TRUE(refbuf_pop(&k));
  }
  refbuf_stats_t st;
  refbuf_stats(&st);
  EXPECT_EQ(st.gaps, 0u);
  EXPECT_EQ(st.overflows, 0u);
}

TEST_F(RefBuf, GapsAndUnderrunsAreCounted) {
  refbuf_init();
  reference_knot_t a = knot(1.0f), b = knot(0.5f);
  refbuf_push(&a);
  refbuf_push(&b);  // goes back in time
  refbuf_note_underrun();
  refbuf_stats_t st;
  refbuf_stats(&st);
  EXPECT_EQ(st.gaps, 1u);
  EXPECT_EQ(st.underruns, 1u);
}
