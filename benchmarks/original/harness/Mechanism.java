package origharness;

import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.Collections;
import java.util.List;
import java.util.Locale;
import java.util.Map;
import java.util.Random;

import org.jbox2d.common.Vec2;
import org.jbox2d.dynamics.Body;
import org.jbox2d.dynamics.Fixture;
import org.jbox2d.dynamics.World;
import org.jbox2d.dynamics.joints.Joint;
import org.jbox2d.dynamics.joints.TopDownFrictionJoint;

import za.redbridge.simulator.PlacementArea;
import za.redbridge.simulator.Simulation;
import za.redbridge.simulator.object.ResourceObject;
import za.redbridge.simulator.object.RobotObject;

/**
 * Why the original moves medium resources with one robot and large ones with two: the transport scenes
 * of Calib (carry at the weld pose, push with the pickup off) run with one part of the original changed
 * at a time, in the original's own objects. The update order is stepped here (target area, robots,
 * resources and the physics call, shuffled per step with java.util.Random(seed) as MASON's schedule
 * shuffles them, or in insertion order), so that the physics call's iteration count can change too.
 *
 * Variants (argument list, or all): base; static=kinetic (the resources' TopDownFrictionJoint static
 * force and torque set to their kinetic ones); iters=1 (World.step(0.1, 1, 3)); iters=30; nowarm
 * (World.setWarmStarting(false)); robot-e=0 (robots' restitution 0 instead of 1.0); nodamp (the robots'
 * forward "lateral" impulse: cannot be removed from outside, so this variant is absent).
 *
 * usage: Mechanism SEEDS VARIANT...   prints | variant | figure | shuffled mean [min, max] | fixed |
 */
public class Mechanism {

    static int velocityIterations = 6;
    static boolean staticIsKinetic = false, warmStarting = true, robotElastic = true;

    static Object field(Object obj, Class<?> cls, String name) {
        try {
            Field f = cls.getDeclaredField(name);
            f.setAccessible(true);
            return f.get(obj);
        } catch (ReflectiveOperationException e) {
            throw new RuntimeException(e);
        }
    }

    static void setFloat(Object obj, String name, float value) {
        try {
            Field f = TopDownFrictionJoint.class.getDeclaredField(name);
            f.setAccessible(true);
            f.setFloat(obj, value);
        } catch (ReflectiveOperationException e) {
            throw new RuntimeException(e);
        }
    }

    static float getFloat(Object obj, String name) {
        return (Float) field(obj, TopDownFrictionJoint.class, name);
    }

    /** A scene's world, stepped by us: shuffled (seeded) or fixed order, our iteration count. */
    static class Stepper {
        final World world;
        final List<sim.engine.Steppable> order = new ArrayList<>();
        final Random random;
        final boolean shuffled;
        final Simulation sim;

        Stepper(Calib.Scene s, long seed, boolean shuffled) {
            sim = s.sim;
            world = (World) field(sim, Simulation.class, "physicsWorld");
            Object area = field(sim, Simulation.class, "placementArea");
            Map<?, ?> placements = (Map<?, ?>) field(area, PlacementArea.class, "placements");
            for (Object o : placements.keySet()) order.add((sim.engine.Steppable) o);
            order.add(st -> world.step(0.1f, velocityIterations, 3));
            random = new Random(seed);
            this.shuffled = shuffled;
            world.setWarmStarting(warmStarting);
            if (!robotElastic) {
                for (RobotObject r : s.robots) {
                    for (Fixture f = r.getBody().getFixtureList(); f != null; f = f.getNext()) f.setRestitution(0f);
                }
            }
            if (staticIsKinetic) {
                for (ResourceObject res : s.resources) {
                    for (Joint j = world.getJointList(); j != null; j = j.getNext()) {
                        if (j instanceof TopDownFrictionJoint && j.getBodyA() == res.getBody()) {
                            setFloat(j, "staticFrictionForce", getFloat(j, "kineticFrictionForce"));
                            setFloat(j, "staticFrictionTorque", getFloat(j, "kineticFrictionTorque"));
                        }
                    }
                }
            }
        }

        void step(int n) {
            for (int i = 0; i < n; i++) {
                List<sim.engine.Steppable> now = new ArrayList<>(order);
                if (shuffled) Collections.shuffle(now, random);
                for (sim.engine.Steppable o : now) o.step(sim);
            }
        }
    }

    /** Calib.carry at the weld pose (steps 0-30), stepped by a Stepper. */
    static double carry(int size, int n, long seed, boolean shuffled) {
        float half = Calib.SIDE[size] / 2;
        Calib.Scene s = new Calib.Scene();
        for (int i = 0; i < n; i++) {
            s.robot(Calib.pose(10 + (i - (n - 1) / 2.0) * 0.35, 12 + half + 0.16, -Math.PI / 2), 1, 1);
        }
        s.resource(size, Calib.pose(10, 12, 0)).start(seed);
        ResourceObject res = s.resources.get(0);
        for (RobotObject robot : s.robots) {
            ResourceObject.AnchorPoint anchor = res.getClosestAnchorPoint(robot.getBody().getPosition());
            Vec2 w = res.getBody().getWorldPoint(anchor.getPosition());
            robot.getBody().setTransform(new Vec2(w.x, w.y + Calib.R + 0.01f), (float) (-Math.PI / 2));
            if (!res.tryPickup(robot)) throw new IllegalStateException("pickup refused");
        }
        Stepper st = new Stepper(s, seed, shuffled);
        Vec2 a = res.getBody().getPosition().clone();
        st.step(30);
        return Calib.dist(res.getBody().getPosition(), a) / 3.0;
    }

    /** Calib.push with the pickup off, stepped by a Stepper. */
    static double push(int size, int n, long seed, boolean shuffled) {
        float half = Calib.SIDE[size] / 2;
        Calib.Scene s = new Calib.Scene();
        for (int i = 0; i < n; i++) {
            s.robot(Calib.pose(10 + (i - (n - 1) / 2.0) * 0.302, 12 - half - 0.152, Math.PI / 2), 1, 1);
        }
        s.resource(size, Calib.pose(10, 12, 0)).start(seed);
        s.resources.get(0).setCollected(true);
        Stepper st = new Stepper(s, seed, shuffled);
        st.step(30);
        return Calib.dist(s.resources.get(0).getBody().getPosition(), new Vec2(10, 12)) / 3.0;
    }

    interface Scene { double at(int size, int n, long seed, boolean shuffled); }

    static void rows(String variant, int seeds) {
        String[] names = {"small", "medium", "large"};
        int[][] cases = {{0, 1}, {1, 1}, {1, 2}, {2, 1}, {2, 2}, {2, 3}};
        for (int kind = 0; kind < 2; kind++) {
            Scene scene = kind == 0 ? Mechanism::carry : Mechanism::push;
            for (int[] c : cases) {
                double sum = 0, lo = 1e9, hi = -1e9;
                for (int sd = 1; sd <= seeds; sd++) {
                    double v = scene.at(c[0], c[1], sd, true);
                    sum += v; lo = Math.min(lo, v); hi = Math.max(hi, v);
                }
                double fixed = scene.at(c[0], c[1], 1, false);
                System.out.printf("| %s | %s, %d %s | %.3f [%.3f, %.3f] | %.3f |%n", variant, names[c[0]], c[1],
                        kind == 0 ? "joined robot(s), at weld pose, steps 0-30 (m/s)" : "robot(s) pushing, pickup off (m/s)",
                        sum / seeds, lo, hi, fixed);
            }
        }
    }

    public static void main(String[] args) {
        Locale.setDefault(Locale.ROOT);
        int seeds = Integer.parseInt(args[0]);
        System.out.println("| variant | figure | shuffled (java.util.Random seeds 1.." + seeds + ") | fixed |");
        System.out.println("| --- | --- | --- | --- |");
        for (int i = 1; i < args.length; i++) {
            String v = args[i];
            velocityIterations = 6; staticIsKinetic = false; warmStarting = true; robotElastic = true;
            if (v.equals("static=kinetic")) staticIsKinetic = true;
            else if (v.startsWith("iters=")) velocityIterations = Integer.parseInt(v.substring(6));
            else if (v.equals("nowarm")) warmStarting = false;
            else if (v.equals("robot-e=0")) robotElastic = false;
            else if (!v.equals("base")) throw new IllegalArgumentException(v);
            rows(v, seeds);
        }
    }
}
