//! The plant simulator of thesis §11.1: multibody plant with rotors, motors, battery, sensors, estimators, missions, PID baseline.
