# The layers of doblab (docs/architecture.md), lowest first: "name|folder|layers it may include".
# A file may include its own layer's headers and those of the layers named here, nothing else;
# cmake/check_layers.cmake enforces it at configure and build time, and each layer's library
# links exactly these (so a call upwards does not link either).
set(DOBLAB_CORE_LAYERS base model scenario loop analysis rundir runtime study)
set(core "base model scenario loop analysis rundir runtime study")
set(DOBLAB_LAYERS
  "base|core/base|"
  "model|core/model|base"
  "scenario|core/scenario|base model"
  "loop|core/loop|base model scenario"
  "analysis|core/analysis|base model scenario loop"
  "rundir|core/rundir|base model scenario loop analysis"
  "runtime|core/runtime|base model scenario loop analysis rundir"
  "study|core/study|base model scenario loop analysis rundir runtime"
  "transport|transport|${core}"
  "session|session|${core} transport"
  "dashboard|dashboard|${core}"
  "launch|launch|${core} transport session"
  "nodes|nodes|${core} transport session dashboard"
  "cli|cli|${core} transport session dashboard launch"
  "bench|bench|${core} transport session")
unset(core)
# Headers of outside libraries a layer must not see: the core has no DDS and no HTTP, the
# dashboard no DDS.
set(DOBLAB_LAYER_FORBIDDEN
  "core|fastdds/ fastrtps/ fastcdr/ httplib doblab.h doblabPubSubTypes.h websocketpp/"
  "dashboard|fastdds/ fastrtps/ fastcdr/ doblab.h doblabPubSubTypes.h")
