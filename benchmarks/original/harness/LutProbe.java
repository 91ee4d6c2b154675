package origharness;

import java.util.Locale;
import java.util.Random;

import org.jbox2d.common.MathUtils;
import org.jbox2d.common.Rot;
import org.jbox2d.common.Settings;

/**
 * JBox2D's rotations as the original's fork computes them: Settings.SINCOS_LUT_ENABLED (true in the fork)
 * rounds every MathUtils.sin / cos through a table, and Rot.set(angle), which sets each body's
 * transform, uses them. Prints the settings, then for each angle (float) MathUtils.cos, MathUtils.sin and
 * Rot's c and s, all as floats.
 * usage: LutProbe N   N random angles in [-pi, pi] (java.util.Random(1)) after angles within 1e-3 rad
 * of the four axes
 */
public class LutProbe {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        System.out.printf("settings lut %b lerp %b precision %.9g length %d%n", Settings.SINCOS_LUT_ENABLED,
                Settings.SINCOS_LUT_LERP, Settings.SINCOS_LUT_PRECISION, Settings.SINCOS_LUT_LENGTH);
        java.util.List<Float> angles = new java.util.ArrayList<>();
        for (double axis : new double[]{0, Math.PI / 2, Math.PI, -Math.PI / 2}) {
            for (double off : new double[]{-1e-3, -3e-4, -1e-4, -3e-5, 0, 3e-5, 1e-4, 3e-4, 1e-3}) {
                angles.add((float) (axis + off));
            }
        }
        Random random = new Random(1);
        int n = Integer.parseInt(args[0]);
        for (int i = 0; i < n; i++) angles.add((float) ((random.nextDouble() * 2 - 1) * Math.PI));
        Rot rot = new Rot();
        for (float a : angles) {
            rot.set(a);
            System.out.printf("%.9g %.9g %.9g %.9g %.9g%n", a, MathUtils.cos(a), MathUtils.sin(a), rot.c, rot.s);
        }
    }
}
