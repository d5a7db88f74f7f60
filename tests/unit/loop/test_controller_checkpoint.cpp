// Checkpoints carry the controller's memory bit for bit (docs/design.md §8, warm restart).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/loop/controller_checkpoint.hpp"

using namespace doblab;

TEST(ControllerCheckpoint, TextRoundTripIsBitExact) {
  ControllerCheckpoint c;
  c.k = 149;
  c.state.pd.e_prev = -0.1 / 3.0;
  c.state.pd.q_prev = 1.0 + 1e-16 * 3;
  c.state.pd.started = true;
  c.state.dob.tau_hat = 0.2023;
  c.state.dob.v_prev = std::nextafter(1.0, 2.0);
  c.state.dob.current_prev = -5e-324;  // a subnormal survives too
  c.state.velocity.v_filtered = 0.0;
  const ControllerCheckpoint back = checkpoint_from_text(checkpoint_text(c), "cp.json");
  EXPECT_EQ(back.k, 149);
  const auto a = checkpoint_values(c.state), b = checkpoint_values(back.state);
  ASSERT_EQ(a.size(), 7u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(std::memcmp(&a[i], &b[i], sizeof(double)), 0) << i;
  EXPECT_TRUE(back.state.pd.started);
}

TEST(ControllerCheckpoint, RejectsWhatIsNotACheckpoint) {
  auto msg = [](const std::string& text) {
    try {
      checkpoint_from_text(text, "cp.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(msg("{}"), "cp.json: not a controller checkpoint (expected {\"k\": integer, \"state\": [hex, ...]})");
  EXPECT_EQ(msg("{\"k\": 1, \"state\": [\"xyz\"]}"), "cp.json: not a controller checkpoint (state entries are 16 hex digits)");
  EXPECT_EQ(msg("{\"k\": 1, \"state\": [\"3ff0000000000000\"]}"),
            "cp.json: not a controller checkpoint (expected 7 finite values)");
  // NaN (7ff8...) in a checkpoint is refused: it would be applied to the loop
  EXPECT_EQ(msg("{\"k\": 1, \"state\": [\"7ff8000000000000\",\"0\",\"0\",\"0\",\"0\",\"0\",\"0\"]}"),
            "cp.json: not a controller checkpoint (state entries are 16 hex digits)");
  EXPECT_EQ(msg("{\"k\": 1, \"state\": [\"7ff8000000000000\",\"0000000000000000\",\"0000000000000000\","
                "\"0000000000000000\",\"0000000000000000\",\"0000000000000000\",\"0000000000000000\"]}"),
            "cp.json: not a controller checkpoint (expected 7 finite values)");
  EXPECT_EQ(msg("{\"k\": -1, \"state\": [\"0000000000000000\",\"0000000000000000\",\"0000000000000000\","
                "\"0000000000000000\",\"0000000000000000\",\"0000000000000000\",\"0000000000000000\"]}"),
            "cp.json: not a controller checkpoint (k must be >= 0)");
}
