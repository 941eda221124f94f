//! Interpreted reference: the thesis' kinematics and dynamics (chapter 3) written plainly with
//! nalgebra, sizes at run time. It is the oracle the generated kernels are measured against.
