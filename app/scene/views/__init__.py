"""What the 3D scene draws that several tabs share: the legs, DecARt-S beside DecARt, axes, knee, labels."""
