/* paths.h - where the shipped robot files are found at run time. */
#ifndef DH_PATHS_H
#define DH_PATHS_H

/* the installed robot directory: <dir of the running binary>/../share/dhsolve/robots when
 * that is a directory (an installed or relocated tree), else the directory compiled in
 * from DATADIR.  the result lives in a static buffer. */
const char *dh_robot_dir(void);

#endif
