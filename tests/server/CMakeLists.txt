auvhunt_test(server_test
  SOURCES world_service_test.cc world_registry_test.cc secure_service_test.cc
  LIBS auvhunt_server auvhunt_planning auvhunt_predictor_slot auvhunt_wire auvhunt_credentials auvhunt_remote auvhunt_sim gRPC::grpc++)
target_include_directories(server_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(server_test auvhunt-world)

# The learner service end to end: real auvhunt-learner / auvhunt-world processes.
auvhunt_test(learner_service_test
  SOURCES learner_service_test.cc
  LIBS auvhunt_learner_service auvhunt_proto gRPC::grpc++)
target_include_directories(learner_service_test PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(learner_service_test auvhunt-learner auvhunt-world auvhunt)

# The rendezvous store of data-parallel runs, served and called in-process.
auvhunt_test(rendezvous_service_test
  SOURCES rendezvous_service_test.cc
  LIBS auvhunt_rendezvous auvhunt_remote auvhunt_credentials gRPC::grpc++)
