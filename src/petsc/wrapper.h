/* The slice of PETSc that rubberfric binds: SNES (and through it KSP, PC, Mat, Vec, IS). */
#include <petscsnes.h>
#include <petscksp.h>
