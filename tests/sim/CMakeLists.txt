auvhunt_test(sim_test
  SOURCES vehicle_test.cc delay_test.cc rules_test.cc evader_test.cc episode_test.cc
          batch_test.cc scripted_policy_test.cc env_spec_test.cc observation_codec_test.cc
          ring_pursuit_test.cc residual_env_test.cc difficulty_test.cc
  LIBS auvhunt_sim)
