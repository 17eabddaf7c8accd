auvhunt_test(learner_test
  SOURCES sac_agent_test.cc replay_buffer_test.cc trainer_test.cc predictors_test.cc predicting_env_test.cc
          group_predictor_test.cc
  LIBS auvhunt_learner)
