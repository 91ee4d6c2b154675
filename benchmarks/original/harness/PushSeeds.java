package origharness;

import java.util.Locale;

/**
 * Calib's push scenes (pickup off, MASON's own shuffled schedule, MersenneTwisterFast seeded as SimConfig
 * does) over more seeds than Calib's 10: usage PushSeeds FIRST LAST; prints one line per scene and seed:
 * size n seed speed.
 */
public class PushSeeds {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        long first = Long.parseLong(args[0]), last = Long.parseLong(args[1]);
        int[][] scenes = {{1, 1}, {1, 2}, {1, 3}, {2, 3}, {0, 2}, {2, 2}};
        for (int[] sc : scenes) {
            for (long s = first; s <= last; s++) {
                double[] r = Calib.push(sc[0], sc[1], s, false);
                System.out.printf("%d %d %d %.5f%n", sc[0], sc[1], s, r[0]);
            }
        }
    }
}
