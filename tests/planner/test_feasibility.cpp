// The envelope: under the seed profile and the seed's contact model the seed's one-ball heights
// 0.2, 0.75 and 2 m are feasible.
#include <gtest/gtest.h>

#include "feasibility.hpp"
#include "planner_config.hpp"

using namespace juggler;
using namespace juggler::planner;

TEST(Feasibility, SeedProfileReproducesTheSeedHeights) {
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "seed");
  set_contact_model(&cfg, ContactModel::Instant);
  cfg.traj.nlopt_max_time_s = 1.0;
  Planner pl(load_robot("iiwa7", "seed"), cfg);
  EnvelopeOptions eo;
  eo.dwell_step_s = 0.05;
  for (double h : {0.2, 0.75, 2.0}) {
    double D = 0;
    std::string why;
    EXPECT_TRUE(feasible_apex(pl, 1, h, eo, &D, &why)) << h << " m: " << why;
    ASSERT_EQ(pl.set_pattern({1, h, D}), "");
    EXPECT_TRUE(pl.nominal().cycle_check.ok());
  }
}

TEST(Feasibility, ManufacturerEnvelopeIsBelowTheSeeds) {
  PlannerConfig cfg;
  load_planner_config(default_planner_config(), &cfg, nullptr, "manufacturer");
  cfg.traj.nlopt_max_time_s = 1.0;
  Planner pl(load_robot("iiwa7", "manufacturer"), cfg);
  double D = 0;
  std::string why;
  EXPECT_FALSE(feasible_apex(pl, 1, 2.0, EnvelopeOptions{}, &D, &why));
  EXPECT_FALSE(why.empty());
}
