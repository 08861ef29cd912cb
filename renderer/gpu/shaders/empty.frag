// Stencil-only passes: color writes are masked off; the fragment only updates the stencil.
void main() {}
