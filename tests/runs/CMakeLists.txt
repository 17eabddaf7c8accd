auvhunt_test(runs_test
  SOURCES run_spec_test.cc
  LIBS auvhunt_runs auvhunt_torch_stubs)
