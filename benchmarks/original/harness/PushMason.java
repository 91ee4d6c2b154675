package origharness;

import java.util.Locale;

import org.jbox2d.common.Vec2;

/**
 * Calib's push of a medium box by one robot (pickup off) under MASON's own shuffled schedule, with a far
 * witness robot spinning (as Calib's orderProbe) so that each call of the pusher is known to come before or
 * after the step's physics. usage: PushMason FIRST LAST; per seed: "seed speed flags" (flags: 1 = the
 * pusher acted before the physics of that step, steps 0..29).
 */
public class PushMason {
    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        for (long seed = Long.parseLong(args[0]); seed <= Long.parseLong(args[1]); seed++) {
            float half = Calib.SIDE[1] / 2;
            Calib.Scene s = new Calib.Scene();
            s.robot(Calib.pose(15, 17, 0), -1, 1);
            s.robot(Calib.pose(10, 12 - half - 0.152, Math.PI / 2), 1, 1);
            s.resource(1, Calib.pose(10, 12, 0)).start(seed);
            s.resources.get(0).setCollected(true);
            s.robots.get(0).getBody().setAngularVelocity(5f);  // the witness's angle changes in every physics step
            s.probing = true;
            StringBuilder vs = new StringBuilder();
            for (int t = 0; t < 30; t++) {
                s.step(1);
                vs.append(String.format(" %.4f", s.resources.get(0).getBody().getLinearVelocity().y));
                if (System.getenv("DETAIL") != null) System.err.printf("seed %d step %d box %.4f robot %.4f gap %.4f%n", seed, t, s.resources.get(0).getBody().getLinearVelocity().y, s.robots.get(1).getBody().getLinearVelocity().y, s.resources.get(0).getBody().getPosition().y - s.robots.get(1).getBody().getPosition().y);
            }
            int[] flags = new int[31];
            java.util.Arrays.fill(flags, -1);
            for (int[] c : s.calls) if (c[1] == 1 && c[0] <= 30) flags[c[0]] = c[2];
            StringBuilder b = new StringBuilder();
            for (int t = 0; t < 30; t++) b.append(flags[t]);
            double v = Calib.dist(s.resources.get(0).getBody().getPosition(), new Vec2(10, 12)) / 3.0;
            System.out.printf("%d %.5f %s%s%n", seed, v, b, vs);
        }
    }
}
