//! Real-time pieces of the flight runtime (thesis §10.3): fixed-rate loop timing, latency histograms.
