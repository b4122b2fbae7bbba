//! The discrete element engine: particles, contact laws, neighbour search,
//! integration. Knows nothing of FMI.
