#include "src/model/arm_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace exo {
namespace {

/// The Flexos paper's arm model (Section II-D, Table II): segment masses and lengths
/// as fractions of body weight and stature, centres of mass at half length (hand at a
/// third), external load 5 % of body weight.
ArmModelConfig paper_arm_config() {
  ArmModelConfig config;
  config.arm_mass_fraction = 0.0264;
  config.forearm_mass_fraction = 0.01531;
  config.hand_mass_fraction = 0.00612;
  config.arm_length_fraction = 0.1735;
  config.forearm_length_fraction = 0.1572;
  config.hand_length_fraction = 0.1054;
  config.arm_com_fraction = 0.5;
  config.forearm_com_fraction = 0.5;
  config.hand_com_fraction = 0.3333333333333333;
  config.load_mass_fraction = 0.05;
  config.gravity_m_per_s2 = 9.81;
  return config;
}

/// Table II's subject.
constexpr Anthropometry kPaperSubject{75.0, 1.80};
constexpr double kPaperLoadKg = 3.75;
constexpr double kPaperAssistNm = 5.0;
/// Table III prints two decimals: a value matches when it rounds to the printed one.
constexpr double kPrintedTolerance = 0.005;

struct PaperCase {
  const char* name;
  double shoulder_deg;
  double elbow_deg;
  double bio_Nm;
  double bio_load_Nm;
  double assist_pct_of_bio;
  double assist_pct_of_bio_load;
};

/// Table III, with the overhead τbio+load corrected (seed-digest.md §2).
const PaperCase kTableThree[] = {
    {"worst case: arm horizontal, elbow straight", 90.0, 0.0, 11.11, 35.33, 45.01, 14.15},
    {"overhead task: shoulder and elbow at 90 deg", 90.0, 90.0, 7.96, 19.45, 62.84, 25.71},
};

TEST(ArmModelConfig, PaperConfigIsValid) {
  const Status status = paper_arm_config().validate();
  EXPECT_TRUE(status.ok()) << status.message();
}

TEST(ArmModel, GivesTableThreeBiologicalTorquesWithAndWithoutTheLoad) {
  const ArmModelConfig config = paper_arm_config();
  for (const PaperCase& row : kTableThree) {
    SCOPED_TRACE(row.name);
    EXPECT_NEAR(shoulder_gravity_torque_Nm(config, kPaperSubject, row.shoulder_deg, row.elbow_deg, 0.0),
                row.bio_Nm, kPrintedTolerance);
    EXPECT_NEAR(
        shoulder_gravity_torque_Nm(config, kPaperSubject, row.shoulder_deg, row.elbow_deg, kPaperLoadKg),
        row.bio_load_Nm, kPrintedTolerance);
  }
}

TEST(ArmModel, OverheadWithLoadIsNineteenPointFourFiveNotThePrintedTwentyPointThreeEight) {
  constexpr double kPrintedOverheadWithLoadNm = 20.38;  // Table III as printed
  constexpr double kPrintedOverheadPercent = 25.71;     // Table III and the text
  const double bio_load_Nm =
      shoulder_gravity_torque_Nm(paper_arm_config(), kPaperSubject, 90.0, 90.0, kPaperLoadKg);
  EXPECT_NEAR(bio_load_Nm, 19.45, kPrintedTolerance);
  EXPECT_GT(std::fabs(bio_load_Nm - kPrintedOverheadWithLoadNm), 0.9);
  // The paper's own percentage is 5 N·m over the model's value, not over 20.38 N·m.
  EXPECT_NEAR(100.0 * kPaperAssistNm / bio_load_Nm, kPrintedOverheadPercent, kPrintedTolerance);
  EXPECT_GT(std::fabs(100.0 * kPaperAssistNm / kPrintedOverheadWithLoadNm - kPrintedOverheadPercent), 1.0);
}

TEST(ArmTorqueReport, FiveNewtonMetresRelieveTheTableThreeShares) {
  const ArmModelConfig config = paper_arm_config();
  for (const PaperCase& row : kTableThree) {
    SCOPED_TRACE(row.name);
    const ArmTorqueReport report = arm_torque_report(config, kPaperSubject, row.shoulder_deg, row.elbow_deg,
                                                     kPaperLoadKg, kPaperAssistNm);
    EXPECT_NEAR(report.bio_Nm, row.bio_Nm, kPrintedTolerance);
    EXPECT_NEAR(report.bio_load_Nm, row.bio_load_Nm, kPrintedTolerance);
    EXPECT_EQ(report.load_kg, kPaperLoadKg);
    EXPECT_EQ(report.assist_Nm, kPaperAssistNm);
    EXPECT_NEAR(report.assist_pct_of_bio, row.assist_pct_of_bio, kPrintedTolerance);
    EXPECT_NEAR(report.assist_pct_of_bio_load, row.assist_pct_of_bio_load, kPrintedTolerance);
  }
}

TEST(ArmModel, HangingStraightArmNeedsNoShoulderTorque) {
  const ArmModelConfig config = paper_arm_config();
  for (double load_kg : {0.0, kPaperLoadKg}) {
    SCOPED_TRACE("load " + std::to_string(load_kg) + " kg");
    EXPECT_NEAR(shoulder_gravity_torque_Nm(config, kPaperSubject, 0.0, 0.0, load_kg), 0.0, 1e-12);
  }
}

TEST(ArmModel, StraightArmTorqueFollowsTheSineOfShoulderFlexionSymmetricAboutNinety) {
  const ArmModelConfig config = paper_arm_config();
  const double horizontal_Nm = shoulder_gravity_torque_Nm(config, kPaperSubject, 90.0, 0.0, kPaperLoadKg);
  for (double offset_deg = 0.0; offset_deg <= 90.0; offset_deg += 7.5) {
    SCOPED_TRACE("90 deg +/- " + std::to_string(offset_deg) + " deg");
    const double below_Nm =
        shoulder_gravity_torque_Nm(config, kPaperSubject, 90.0 - offset_deg, 0.0, kPaperLoadKg);
    const double above_Nm =
        shoulder_gravity_torque_Nm(config, kPaperSubject, 90.0 + offset_deg, 0.0, kPaperLoadKg);
    EXPECT_NEAR(above_Nm, below_Nm, 1e-12);
    EXPECT_NEAR(below_Nm, horizontal_Nm * std::cos(offset_deg * std::numbers::pi / 180.0), 1e-12);
    EXPECT_GE(above_Nm, 0.0);
  }
}

TEST(ArmModel, ForearmHeldForwardFromAHangingUpperArmLoadsOnlyForearmHandAndLoad) {
  const ArmModelConfig config = paper_arm_config();
  const double forearm_length_m = config.forearm_length_fraction * kPaperSubject.height_m;
  const double hand_com_m =
      forearm_length_m + config.hand_com_fraction * config.hand_length_fraction * kPaperSubject.height_m;
  const double expected_Nm =
      config.gravity_m_per_s2 *
      (config.forearm_mass_fraction * kPaperSubject.mass_kg * config.forearm_com_fraction * forearm_length_m +
       (config.hand_mass_fraction * kPaperSubject.mass_kg + kPaperLoadKg) * hand_com_m);
  EXPECT_NEAR(shoulder_gravity_torque_Nm(config, kPaperSubject, 0.0, 90.0, kPaperLoadKg), expected_Nm, 1e-12);
  // Extending the elbow backwards mirrors the forearm behind the body.
  EXPECT_NEAR(shoulder_gravity_torque_Nm(config, kPaperSubject, 0.0, -90.0, kPaperLoadKg), -expected_Nm,
              1e-12);
}

TEST(ArmModel, LoadAddsItsWeightTimesTheHandMomentArm) {
  const ArmModelConfig config = paper_arm_config();
  const struct {
    const char* name;
    double shoulder_deg;
    double elbow_deg;
    double hand_com_x_m;
  } cases[] = {
      {"arm horizontal, elbow straight", 90.0, 0.0,
       (config.arm_length_fraction + config.forearm_length_fraction +
        config.hand_com_fraction * config.hand_length_fraction) *
           kPaperSubject.height_m},
      {"overhead task", 90.0, 90.0, config.arm_length_fraction * kPaperSubject.height_m},
      {"arm straight overhead", 180.0, 0.0, 0.0},
  };
  for (const auto& row : cases) {
    SCOPED_TRACE(row.name);
    const double without_Nm =
        shoulder_gravity_torque_Nm(config, kPaperSubject, row.shoulder_deg, row.elbow_deg, 0.0);
    for (double load_kg : {1.0, 3.0, 5.0}) {
      SCOPED_TRACE("load " + std::to_string(load_kg) + " kg");
      EXPECT_NEAR(
          shoulder_gravity_torque_Nm(config, kPaperSubject, row.shoulder_deg, row.elbow_deg, load_kg) -
              without_Nm,
          load_kg * config.gravity_m_per_s2 * row.hand_com_x_m, 1e-12);
    }
  }
}

TEST(ArmTorqueReport, NegativeLoadSelectsTheDefaultShareOfBodyWeight) {
  const ArmModelConfig config = paper_arm_config();
  const ArmTorqueReport by_default =
      arm_torque_report(config, kPaperSubject, 90.0, 0.0, -1.0, kPaperAssistNm);
  const ArmTorqueReport explicit_load =
      arm_torque_report(config, kPaperSubject, 90.0, 0.0, kPaperLoadKg, kPaperAssistNm);
  EXPECT_DOUBLE_EQ(by_default.load_kg, kPaperLoadKg);
  EXPECT_DOUBLE_EQ(by_default.bio_load_Nm, explicit_load.bio_load_Nm);
  EXPECT_DOUBLE_EQ(by_default.assist_pct_of_bio_load, explicit_load.assist_pct_of_bio_load);
  const ArmTorqueReport no_load = arm_torque_report(config, kPaperSubject, 90.0, 0.0, 0.0, kPaperAssistNm);
  EXPECT_EQ(no_load.load_kg, 0.0);
  EXPECT_EQ(no_load.bio_load_Nm, no_load.bio_Nm);
}

TEST(ArmTorqueReport, ZeroTorqueReportsZeroPercentInsteadOfDividingByZero) {
  const struct {
    const char* name;
    double shoulder_deg;
  } cases[] = {{"arm hanging down", 0.0}, {"arm straight overhead", 180.0}};
  for (const auto& row : cases) {
    SCOPED_TRACE(row.name);
    const ArmTorqueReport report = arm_torque_report(paper_arm_config(), kPaperSubject, row.shoulder_deg, 0.0,
                                                     kPaperLoadKg, kPaperAssistNm);
    EXPECT_EQ(report.bio_Nm, 0.0);
    EXPECT_EQ(report.bio_load_Nm, 0.0);
    EXPECT_EQ(report.assist_pct_of_bio, 0.0);
    EXPECT_EQ(report.assist_pct_of_bio_load, 0.0);
  }
}

TEST(ArmModelConfig, RefusesFractionsOutsideZeroToOneAndNonPositiveGravityNamingTheKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const struct {
    const char* name;
    double ArmModelConfig::*field;
    double value;
    const char* message;
  } cases[] = {
      {"upper mass zero", &ArmModelConfig::arm_mass_fraction, 0.0,
       "arm.upper_mass_fraction: must be in (0, 1] (got 0)"},
      {"forearm mass above one", &ArmModelConfig::forearm_mass_fraction, 1.5,
       "arm.forearm_mass_fraction: must be in (0, 1] (got 1.5)"},
      {"hand mass negative", &ArmModelConfig::hand_mass_fraction, -0.1,
       "arm.hand_mass_fraction: must be in (0, 1] (got -0.1)"},
      {"upper length NaN", &ArmModelConfig::arm_length_fraction, nan,
       "arm.upper_length_fraction: must be in (0, 1] (got nan)"},
      {"forearm length zero", &ArmModelConfig::forearm_length_fraction, 0.0,
       "arm.forearm_length_fraction: must be in (0, 1] (got 0)"},
      {"hand length above one", &ArmModelConfig::hand_length_fraction, 2.0,
       "arm.hand_length_fraction: must be in (0, 1] (got 2)"},
      {"upper com zero", &ArmModelConfig::arm_com_fraction, 0.0,
       "arm.upper_com_fraction: must be in (0, 1] (got 0)"},
      {"forearm com above one", &ArmModelConfig::forearm_com_fraction, 1.01,
       "arm.forearm_com_fraction: must be in (0, 1] (got 1.01)"},
      {"hand com negative", &ArmModelConfig::hand_com_fraction, -0.5,
       "arm.hand_com_fraction: must be in (0, 1] (got -0.5)"},
      {"load zero", &ArmModelConfig::load_mass_fraction, 0.0,
       "arm.load_mass_fraction: must be in (0, 1] (got 0)"},
      {"gravity zero", &ArmModelConfig::gravity_m_per_s2, 0.0,
       "arm.gravity_m_per_s2: must be positive (got 0)"},
      {"gravity negative", &ArmModelConfig::gravity_m_per_s2, -9.81,
       "arm.gravity_m_per_s2: must be positive (got -9.81)"},
      {"gravity NaN", &ArmModelConfig::gravity_m_per_s2, nan,
       "arm.gravity_m_per_s2: must be positive (got nan)"},
  };
  for (const auto& row : cases) {
    SCOPED_TRACE(row.name);
    ArmModelConfig config = paper_arm_config();
    config.*row.field = row.value;
    const Status status = config.validate();
    EXPECT_FALSE(status.ok());
    EXPECT_EQ(status.message(), row.message);
  }
}

TEST(ArmModelConfig, AcceptsAFractionOfExactlyOne) {
  ArmModelConfig config = paper_arm_config();
  config.hand_com_fraction = 1.0;
  const Status status = config.validate();
  EXPECT_TRUE(status.ok()) << status.message();
}

TEST(Anthropometry, RefusesNonPositiveMassOrStatureNamingTheField) {
  const struct {
    const char* name;
    Anthropometry anthro;
    const char* message;
  } cases[] = {
      {"zero mass", {0.0, 1.80}, "mass_kg: must be positive (got 0)"},
      {"negative stature", {75.0, -1.8}, "height_m: must be positive (got -1.8)"},
  };
  for (const auto& row : cases) {
    SCOPED_TRACE(row.name);
    const Status status = row.anthro.validate();
    EXPECT_FALSE(status.ok());
    EXPECT_EQ(status.message(), row.message);
  }
  const Status paper = kPaperSubject.validate();
  EXPECT_TRUE(paper.ok()) << paper.message();
}

TEST(ArmTorqueReportJson, RoundTripsThroughAJsonParser) {
  const ArmTorqueReport report =
      arm_torque_report(paper_arm_config(), kPaperSubject, 90.0, 90.0, kPaperLoadKg, kPaperAssistNm);
  const std::string text = arm_torque_report_json(report);
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const nlohmann::json json = nlohmann::json::parse(text);
  ASSERT_TRUE(json.is_object());
  EXPECT_EQ(json.size(), 8u);
  EXPECT_EQ(json.at("type"), "arm_torque");
  EXPECT_EQ(json.at("v"), 1);
  EXPECT_EQ(json.at("bio_Nm").get<double>(), report.bio_Nm);
  EXPECT_EQ(json.at("bio_load_Nm").get<double>(), report.bio_load_Nm);
  EXPECT_EQ(json.at("load_kg").get<double>(), report.load_kg);
  EXPECT_EQ(json.at("assist_Nm").get<double>(), report.assist_Nm);
  EXPECT_EQ(json.at("assist_pct_bio").get<double>(), report.assist_pct_of_bio);
  EXPECT_EQ(json.at("assist_pct_bio_load").get<double>(), report.assist_pct_of_bio_load);
}

TEST(ArmTorqueReportJson, StartsWithTypeAndVersionAndWritesNonFiniteAsNull) {
  ArmTorqueReport report;
  report.bio_Nm = std::numeric_limits<double>::quiet_NaN();
  report.bio_load_Nm = std::numeric_limits<double>::infinity();
  report.load_kg = 3.75;
  report.assist_Nm = 5;
  EXPECT_EQ(arm_torque_report_json(report),
            R"({"type":"arm_torque","v":1,"bio_Nm":null,"bio_load_Nm":null,"load_kg":3.75,)"
            R"("assist_Nm":5,"assist_pct_bio":0,"assist_pct_bio_load":0})");
}

TEST(FormatArmTorqueReport, PrintsTheWorstCaseAsAnAlignedTable) {
  const ArmTorqueReport report =
      arm_torque_report(paper_arm_config(), kPaperSubject, 90.0, 0.0, kPaperLoadKg, kPaperAssistNm);
  EXPECT_EQ(format_arm_torque_report(report),
            "                    torque_Nm  assist_pct\n"
            "arm                     11.11       45.01\n"
            "arm + 3.75 kg load      35.33       14.15\n"
            "assistance               5.00\n");
}

TEST(FormatArmTorqueReport, WidensAColumnForAWideNumberAndKeepsItRightAligned) {
  ArmTorqueReport report;
  report.bio_Nm = 1.5;
  report.bio_load_Nm = 2.25;
  report.load_kg = 12.5;
  report.assist_Nm = 1234567.891;
  report.assist_pct_of_bio = 12345678.0;
  std::istringstream table(format_arm_torque_report(report));
  std::vector<std::string> lines;
  for (std::string line; std::getline(table, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);
  const size_t torque_end = lines[3].size();  // the assistance row ends with its torque
  EXPECT_EQ(lines[3], "assistance           1234567.89");
  for (size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE("line " + std::to_string(i));
    const std::string torque = i == 0 ? "torque_Nm" : i == 1 ? "1.50" : "2.25";
    EXPECT_EQ(lines[i].find(torque) + torque.size(), torque_end);
    EXPECT_EQ(lines[i].size(), lines[1].size());
  }
  EXPECT_EQ(lines[1].substr(lines[1].size() - 12), " 12345678.00");
}

TEST(ArmModelInertia, StraightArmIsTheSumOfTwoRodsAndTwoPointMassesAboutTheShoulder) {
  const ArmModelConfig config = paper_arm_config();
  const double upper_m = 0.1735 * 1.80, forearm_m = 0.1572 * 1.80, hand_m = 0.1054 * 1.80;
  const double upper_kg = 0.0264 * 75, forearm_kg = 0.01531 * 75, hand_kg = 0.00612 * 75;
  const double hand_com_m = upper_m + forearm_m + hand_m / 3;
  const double expected_kg_m2 =
      upper_kg * (upper_m * upper_m / 12 + std::pow(upper_m / 2, 2)) +
      forearm_kg * (forearm_m * forearm_m / 12 + std::pow(upper_m + forearm_m / 2, 2)) +
      (hand_kg + kPaperLoadKg) * hand_com_m * hand_com_m;
  EXPECT_NEAR(shoulder_inertia_kg_m2(config, kPaperSubject, 0, kPaperLoadKg), expected_kg_m2, 1e-12);
}

TEST(ArmModelInertia, FlexingTheElbowOrDroppingTheLoadLowersIt) {
  const ArmModelConfig config = paper_arm_config();
  const double straight = shoulder_inertia_kg_m2(config, kPaperSubject, 0, 0);
  EXPECT_GT(straight, 0.4);  // about 0.5 kg·m² for the paper's subject
  EXPECT_LT(straight, 0.6);
  EXPECT_LT(shoulder_inertia_kg_m2(config, kPaperSubject, 90, 0), straight);
  EXPECT_LT(shoulder_inertia_kg_m2(config, kPaperSubject, 0, 0), shoulder_inertia_kg_m2(config, kPaperSubject, 0, 1));
  // Elbow at 90 deg: the forearm's points lie at sqrt(L1² + s²) from the shoulder.
  const double upper_m = 0.1735 * 1.80, forearm_m = 0.1572 * 1.80, hand_m = 0.1054 * 1.80;
  const double upper_kg = 0.0264 * 75, forearm_kg = 0.01531 * 75, hand_kg = 0.00612 * 75;
  const double expected_kg_m2 =
      upper_kg * (upper_m * upper_m / 12 + std::pow(upper_m / 2, 2)) +
      forearm_kg * (forearm_m * forearm_m / 12 + upper_m * upper_m + std::pow(forearm_m / 2, 2)) +
      hand_kg * (upper_m * upper_m + std::pow(forearm_m + hand_m / 3, 2));
  EXPECT_NEAR(shoulder_inertia_kg_m2(config, kPaperSubject, 90, 0), expected_kg_m2, 1e-12);
}

}  // namespace
}  // namespace exo
