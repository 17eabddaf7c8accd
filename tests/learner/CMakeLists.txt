auvhunt_test(learner_test
  SOURCES sac_agent_test.cc
  LIBS auvhunt_learner)
