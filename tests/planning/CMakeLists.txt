auvhunt_test(planning_test
  SOURCES validity_checker_test.cc path_planner_test.cc planner_policy_test.cc
  LIBS auvhunt_planning)
