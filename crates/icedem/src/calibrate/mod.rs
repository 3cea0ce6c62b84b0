//! Virtual strength tests on bonded specimens (SPEC §4 `calibrate`): a three-point bending
//! beam and a uniaxial compression prism, built with given micro-parameters.
