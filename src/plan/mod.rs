//! The bundled probabilistic planner (heuristics over the all-outcomes determinisation,
//! LRTDP and others) and the plan validator.
