//! Links of the flight runtime (thesis Ch. 10): MSP to the flight controller, the arm MCU protocol, mocap streams.
