/* paths.c - the robot directory, relative to the binary first: an install into one PREFIX
 * after a build for another, a DESTDIR staging tree or a moved tree still finds its robots */
#include "paths.h"

#include <limits.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifndef DHSOLVE_ROBOTDIR
#define DHSOLVE_ROBOTDIR "/usr/local/share/dhsolve/robots"
#endif
#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

const char *dh_robot_dir(void)
{
    static char dir[PATH_MAX + 32];
    static const char rel[] = "/../share/dhsolve/robots";
    ssize_t n = readlink("/proc/self/exe", dir, PATH_MAX);
    if (n <= 0 || n >= PATH_MAX) return DHSOLVE_ROBOTDIR;
    dir[n] = 0;
    char *slash = strrchr(dir, '/');
    if (!slash) return DHSOLVE_ROBOTDIR;
    memcpy(slash, rel, sizeof rel);
    struct stat st;
    if (stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) return dir;
    return DHSOLVE_ROBOTDIR;
}
