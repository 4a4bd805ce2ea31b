// configs/estimator.yaml: read strictly, equal to the built-in defaults; bad files name the key.
#include <gtest/gtest.h>

#include "handkin/estimator/estimator_params.h"
#include "handkin/io/errors.h"

namespace handkin {
namespace {

TEST(EstimatorParams, ConfigFileEqualsBuiltInDefaults) {
  const EstimatorParams p =
      read_estimator_params(std::string(HANDKIN_SOURCE_DIR) + "/configs/estimator.yaml");
  EXPECT_EQ(estimator_params_to_yaml(p), estimator_params_to_yaml(EstimatorParams{}));
}

TEST(EstimatorParams, RoundTrips) {
  EstimatorParams p;
  p.finger.acc_noise_m_s2 = 0.123456789;
  p.finger.use_magnetometer = false;
  const EstimatorParams q = parse_estimator_params(estimator_params_to_yaml(p), "x.yaml");
  EXPECT_EQ(q.finger.acc_noise_m_s2, 0.123456789);
  EXPECT_FALSE(q.finger.use_magnetometer);
}

std::string error_of(const std::string& yaml) {
  try {
    parse_estimator_params(yaml, "cfg.yaml");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EstimatorParams, UnknownMissingAndBadValuesAreErrorsWithTheirPath) {
  const std::string good = estimator_params_to_yaml(EstimatorParams{});
  EXPECT_EQ(error_of(good), "");
  std::string unknown = good;
  unknown.replace(unknown.find("finger:\n"), 8, "finger:\n  acc_nois_m_s2: 1\n");
  EXPECT_NE(error_of(unknown).find("finger.acc_nois_m_s2"), std::string::npos) << error_of(unknown);
  EXPECT_NE(error_of(unknown).find("unknown key"), std::string::npos);

  std::string missing = good;
  const auto pos = missing.find("  mag_gate_ut:");
  missing.erase(pos, missing.find('\n', pos) - pos + 1);
  EXPECT_NE(error_of(missing).find("finger.mag_gate_ut: missing"), std::string::npos)
      << error_of(missing);

  std::string negative = good;
  const auto p2 = negative.find("  acc_noise_m_s2: ");
  negative.replace(p2, negative.find('\n', p2) - p2, "  acc_noise_m_s2: -3");
  const std::string msg = error_of(negative);
  EXPECT_NE(msg.find("cfg.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("finger.acc_noise_m_s2 = -3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;

  std::string word = good;
  const auto p3 = word.find("  use_magnetometer: ");
  word.replace(p3, word.find('\n', p3) - p3, "  use_magnetometer: maybe");
  EXPECT_NE(error_of(word).find("expected true or false"), std::string::npos);

  // The zero-rate update and the abduction prior are validated like the others.
  auto with = [&](const std::string& key, const std::string& value) {
    std::string t = good;
    const auto at = t.find("  " + key + ": ");
    t.replace(at, t.find('\n', at) - at, "  " + key + ": " + value);
    return error_of(t);
  };
  EXPECT_NE(with("rest_rate_sigma_rad_s", "0").find("finger.rest_rate_sigma_rad_s = 0"),
            std::string::npos);
  EXPECT_NE(with("rest_min_s", "-1").find("finger.rest_min_s = -1"), std::string::npos);
  EXPECT_NE(with("magfree_abd_sigma_deg", "x").find("finger.magfree_abd_sigma_deg"),
            std::string::npos);
  EXPECT_EQ(with("magfree_abd_sigma_deg", "0"), "");  // 0: off
  EXPECT_NE(with("magfree_thumb_motion_noise_rad_sqrt_rad", "-0.01")
                .find("finger.magfree_thumb_motion_noise_rad_sqrt_rad = -0.01"),
            std::string::npos);
  EXPECT_EQ(with("magfree_thumb_motion_noise_rad_sqrt_rad", "0"), "");  // 0: off
  EXPECT_NE(with("mcp_abd_huber_deg", "[1]").find("finger.mcp_abd_huber_deg"), std::string::npos);
  EXPECT_EQ(with("mcp_abd_huber_deg", "0"), "");  // 0: plain Gaussian prior
  EXPECT_EQ(with("rest_gyr_rad_s", "0"), "");     // 0: no zero-rate update
  EXPECT_NE(
      with("constraint_sigma_per_flex", "-0.5").find("finger.constraint_sigma_per_flex = -0.5"),
      std::string::npos);
  EXPECT_NE(with("constraint_sigma_per_flex", "-0.5").find("must be >= 0"), std::string::npos);
  EXPECT_EQ(with("constraint_sigma_per_flex", "1"), "");

  // The hand section too, and no setting beyond 1e6 in size or a positive one below 1e-12 (a
  // 1e10 s sensor timeout overflowed int64 nanoseconds; 1e300 noise made every row empty).
  auto hand_with = [&](const std::string& key, const std::string& value) {
    std::string t = good;
    const auto at = t.find("  " + key + ": ", t.find("hand:\n"));
    t.replace(at, t.find('\n', at) - at, "  " + key + ": " + value);
    return error_of(t);
  };
  EXPECT_NE(hand_with("gravity_m_s2", "-9.81").find("hand.gravity_m_s2 = -9.81"),
            std::string::npos);
  EXPECT_NE(hand_with("max_dt_s", "0").find("must be > 0"), std::string::npos);
  EXPECT_NE(hand_with("zupt_sigma_m_s", "-1").find("hand.zupt_sigma_m_s = -1"), std::string::npos);
  EXPECT_EQ(hand_with("acc_noise_rad", "0"), "");  // 0: the default
  EXPECT_NE(hand_with("gyr_noise_rad_s_sqrt_hz", "1e300").find("must be at most 1e6 in size"),
            std::string::npos);
  EXPECT_NE(hand_with("acc_noise_m_s2_sqrt_hz", "1e-300").find("must be at least 1e-12"),
            std::string::npos);
  std::string timeout = good;
  const auto p4 = timeout.find("sensor_timeout_s: ");
  timeout.replace(p4, timeout.find('\n', p4) - p4, "sensor_timeout_s: 1e10");
  EXPECT_NE(error_of(timeout).find("sensor_timeout_s = 1e10"), std::string::npos)
      << error_of(timeout);

  EXPECT_NE(error_of("format: other\n").find("format"), std::string::npos);
  EXPECT_NE(error_of("[1, 2").find("not valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace handkin
